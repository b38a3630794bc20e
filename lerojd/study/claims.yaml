# The paper's findings, each a claim tested on the study's paired-bootstrap CIs (lerojd.study.claims, which
# states the verdict rule; docs/protocol.md, section 9). Adding a claim is one entry. effect = AP(experiment) -
# AP(baseline), test 3D AP in percentage points; `paper` is the paper's own difference for that part.
#
# Claims of LEROjD (lerojd_paper.tex). effect = AP(experiment) - AP(baseline), test 3D AP points.
# Sections: 4.2 = "Evalutation of MSTM on Lidar-only and Mixed Radar + Lidar", 4.3 = "MSTM with Last Radar-Only Step",
# 4.4 = "Cross-Modality KD", 4.5 = "DSVT", 5 = Conclusion, Supp. D = "Evaluation on Voxel R-CNN".
# Fig. 3 parts use region "entire": the caption names no range bin, and its plotted values lie between the SR and MR
# values of the supplementary tables (e.g. L^SSTM_1 is 49.0 in Fig. 3, 56.3 SR / 34.0 MR in Supp. Tab.), so it shows the
# whole 0-50 m area. For those parts `paper` is read from the pgfplots data of Fig. 3 in the .tex.

# The margin of `no effect`: a CI within +-2 AP points is no effect. The seed-noise scale of the mini-VoD study
# (docs/protocol.md, section 7: seed-to-seed differences of a single run of about 2 points).
no_effect_margin: 2.0
claims:
  - claim: abstract-headline-gains
    section: "Abstract"
    quote: "Our results show significant performance gains of up to 4.2 percentage points in mean Average Precision with multi-stage training and up to 3.9 percentage points with knowledge distillation by initializing the student with the teacher's weights."
    expects: gain
    combine: all
    note: "The 4.2 is L^MSTM_{1-1/16/rand}->R in MR (Table 2); the only 3.9 in the tables is feature-KD with teacher RL^SSTM_{1/4/vox} in MR (Table 4; its student is initialized from the teacher, init-only gives 3.4). Also covers the Conclusion's 'Both methods can substantially improve the object detection performance of a radar-only object detector.'"
    parts:
      - {experiment: mstm-L-random-f8-RL-f16-R, baseline: sstm-R, detector: pointpillars, region: mr, class: mAP, paper: 4.2}
      - {experiment: kd-RL-voxel-f4-feature, baseline: sstm-R, detector: pointpillars, region: mr, class: mAP, paper: 3.9}

  - claim: lidar-thinout-degrades
    section: "Sec. 4.2"
    quote: "All thin-out strategies result in an increasing degradation of the detection performance."
    expects: loss
    combine: all
    note: "SSTM on lidar only, Fig. 3 (region entire). Also encodes the next sentences of the paragraph: knn drops only slightly from 1 to 1/2 (text says 0.6; Fig. 3 gives -0.4), voxel has a sharp first drop then a slight one until 1/16, and the first voxel drop is mainly pedestrians (-12.8) vs car (-0.7) and cyclist (-3); these per-class numbers are from the text (no voxel per-step table in the .tex)."
    parts:
      - {experiment: sstm-L-random-f16, baseline: sstm-L-f1, detector: pointpillars, region: entire, class: mAP, paper: -28.6}
      - {experiment: sstm-L-random-f256, baseline: sstm-L-random-f16, detector: pointpillars, region: entire, class: mAP, paper: -11.1}
      - {experiment: sstm-L-knn-f16, baseline: sstm-L-f1, detector: pointpillars, region: entire, class: mAP, paper: -15.9}
      - {experiment: sstm-L-knn-f256, baseline: sstm-L-knn-f16, detector: pointpillars, region: entire, class: mAP, paper: -19.2}
      - {experiment: sstm-L-voxel-f16, baseline: sstm-L-f1, detector: pointpillars, region: entire, class: mAP, paper: -12.5}
      - {experiment: sstm-L-voxel-f256, baseline: sstm-L-voxel-f16, detector: pointpillars, region: entire, class: mAP, paper: -26.3}
      - {experiment: sstm-L-knn-f2, baseline: sstm-L-f1, detector: pointpillars, region: entire, class: mAP, paper: -0.4}
      - {experiment: sstm-L-voxel-f2, baseline: sstm-L-f1, detector: pointpillars, region: entire, class: mAP, paper: -7.1}
      - {experiment: sstm-L-voxel-f16, baseline: sstm-L-voxel-f2, detector: pointpillars, region: entire, class: mAP, paper: -5.4}
      - {experiment: sstm-L-voxel-f2, baseline: sstm-L-f1, detector: pointpillars, region: entire, class: Pedestrian, paper: -12.8}
      - {experiment: sstm-L-voxel-f2, baseline: sstm-L-f1, detector: pointpillars, region: entire, class: Car, paper: -0.7}
      - {experiment: sstm-L-voxel-f2, baseline: sstm-L-f1, detector: pointpillars, region: entire, class: Cyclist, paper: -3.0}

  - claim: knn-voxel-beat-random-thinout
    section: "Sec. 4.2"
    quote: "K-nearest neighbor and voxel-based sampling consistently perform better than random sampling due to keeping a higher point density in areas around objects, which supports object detection."
    expects: gain
    combine: all
    note: "Lidar-only SSTM at equal lidar share, Fig. 3 (entire). The last two parts encode the later sentence 'In the final thin-out stage of L^SSTM and L^MSTM, voxel-based sampling performs worse than k-nearest neighbor sampling' as knn minus voxel at 1/256."
    parts:
      - {experiment: sstm-L-knn-f4, baseline: sstm-L-random-f4, detector: pointpillars, region: entire, class: mAP, paper: 8.6}
      - {experiment: sstm-L-knn-f16, baseline: sstm-L-random-f16, detector: pointpillars, region: entire, class: mAP, paper: 12.8}
      - {experiment: sstm-L-knn-f64, baseline: sstm-L-random-f64, detector: pointpillars, region: entire, class: mAP, paper: 12.2}
      - {experiment: sstm-L-voxel-f4, baseline: sstm-L-random-f4, detector: pointpillars, region: entire, class: mAP, paper: 3.6}
      - {experiment: sstm-L-voxel-f16, baseline: sstm-L-random-f16, detector: pointpillars, region: entire, class: mAP, paper: 16.1}
      - {experiment: sstm-L-voxel-f64, baseline: sstm-L-random-f64, detector: pointpillars, region: entire, class: mAP, paper: 11.5}
      - {experiment: sstm-L-knn-f256, baseline: sstm-L-voxel-f256, detector: pointpillars, region: entire, class: mAP, paper: 3.8}
      - {experiment: mstm-L-knn-f256, baseline: mstm-L-voxel-f256, detector: pointpillars, region: entire, class: mAP, paper: 3.3}

  - claim: lidar-only-mstm-no-benefit
    section: "Sec. 4.2"
    quote: "The multi-stage training does not result in a useful knowledge transfer and, therefore, significant performance benefit for all considered thin-out strategies."
    expects: "no effect"
    combine: all
    note: "L^MSTM vs L^SSTM at the same lidar share, Fig. 3 (entire); the sentence denies a benefit, the paper's differences have both signs."
    parts:
      - {experiment: mstm-L-random-f4, baseline: sstm-L-random-f4, detector: pointpillars, region: entire, class: mAP, paper: -3.7}
      - {experiment: mstm-L-random-f16, baseline: sstm-L-random-f16, detector: pointpillars, region: entire, class: mAP, paper: 1.2}
      - {experiment: mstm-L-knn-f4, baseline: sstm-L-knn-f4, detector: pointpillars, region: entire, class: mAP, paper: 1.8}
      - {experiment: mstm-L-knn-f16, baseline: sstm-L-knn-f16, detector: pointpillars, region: entire, class: mAP, paper: -1.3}
      - {experiment: mstm-L-voxel-f4, baseline: sstm-L-voxel-f4, detector: pointpillars, region: entire, class: mAP, paper: -2.4}
      - {experiment: mstm-L-voxel-f16, baseline: sstm-L-voxel-f16, detector: pointpillars, region: entire, class: mAP, paper: -2.3}

  - claim: mixed-mstm-beats-mixed-sstm
    section: "Sec. 4.2"
    quote: "The MSTM consistently outperforms the SSTM when using k-nearest neighbor or voxel-based sampling."
    expects: gain
    combine: all
    note: "RL^MSTM vs RL^SSTM at the same lidar share, Fig. 3 (entire); also the preceding 'A contrary behavior is observed on the combined radar + lidar point cloud' and following 'Knowledge from the dense point cloud can be transferred to the thin radar + lidar point cloud.'"
    parts:
      - {experiment: mstm-RL-knn-f4, baseline: sstm-RL-knn-f4, detector: pointpillars, region: entire, class: mAP, paper: 1.7}
      - {experiment: mstm-RL-knn-f16, baseline: sstm-RL-knn-f16, detector: pointpillars, region: entire, class: mAP, paper: 2.3}
      - {experiment: mstm-RL-knn-f64, baseline: sstm-RL-knn-f64, detector: pointpillars, region: entire, class: mAP, paper: 5.4}
      - {experiment: mstm-RL-voxel-f4, baseline: sstm-RL-voxel-f4, detector: pointpillars, region: entire, class: mAP, paper: 1.4}
      - {experiment: mstm-RL-voxel-f16, baseline: sstm-RL-voxel-f16, detector: pointpillars, region: entire, class: mAP, paper: 0.4}
      - {experiment: mstm-RL-voxel-f64, baseline: sstm-RL-voxel-f64, detector: pointpillars, region: entire, class: mAP, paper: 4.6}

  - claim: mixed-beats-lidar-only-voxel-best-when-sparse
    section: "Sec. 4.2"
    quote: "Additionally, performance is consistently higher than training just on lidar, especially for voxel-based sub-sampling, which performs best at lower thin-out stages."
    expects: gain
    combine: all
    note: "RL^MSTM vs L^MSTM at 1/16 for each strategy, plus voxel vs knn/random within RL^MSTM at 1/64 ('lower thin-out stages' read as small lidar shares, where Fig. 3 shows voxel on top; at 1/2 it is the lowest). Fig. 3 (entire)."
    parts:
      - {experiment: mstm-RL-random-f16, baseline: mstm-L-random-f16, detector: pointpillars, region: entire, class: mAP, paper: 21.5}
      - {experiment: mstm-RL-knn-f16, baseline: mstm-L-knn-f16, detector: pointpillars, region: entire, class: mAP, paper: 11.3}
      - {experiment: mstm-RL-voxel-f16, baseline: mstm-L-voxel-f16, detector: pointpillars, region: entire, class: mAP, paper: 15.8}
      - {experiment: mstm-RL-voxel-f64, baseline: mstm-RL-knn-f64, detector: pointpillars, region: entire, class: mAP, paper: 9.6}
      - {experiment: mstm-RL-voxel-f64, baseline: mstm-RL-random-f64, detector: pointpillars, region: entire, class: mAP, paper: 5.8}

  - claim: lidar-pretrain-radar-sr-drops
    section: "Sec. 4.3"
    quote: "When considering the pre-training using just lidar data, it is observable that the overall performance drops in the SR bin."
    expects: loss
    combine: all
    note: "L^MSTM_{1-1/16}->R (= mstm-L-<s>-f8-RL-f16-R) vs R^SSTM, Table 2. Ped/Cyc parts encode 'K-nearest neighbor and voxel-based thin-out do not improve the performance in the SR bin for the pedestrian and cyclist class' as a loss, since all of the paper's numbers are negative; 'no effect' would be the alternative reading."
    parts:
      - {experiment: mstm-L-random-f8-RL-f16-R, baseline: sstm-R, detector: pointpillars, region: sr, class: mAP, paper: -0.3}
      - {experiment: mstm-L-knn-f8-RL-f16-R, baseline: sstm-R, detector: pointpillars, region: sr, class: mAP, paper: -1.0}
      - {experiment: mstm-L-voxel-f8-RL-f16-R, baseline: sstm-R, detector: pointpillars, region: sr, class: mAP, paper: -2.6}
      - {experiment: mstm-L-knn-f8-RL-f16-R, baseline: sstm-R, detector: pointpillars, region: sr, class: Pedestrian, paper: -0.4}
      - {experiment: mstm-L-knn-f8-RL-f16-R, baseline: sstm-R, detector: pointpillars, region: sr, class: Cyclist, paper: -2.9}
      - {experiment: mstm-L-voxel-f8-RL-f16-R, baseline: sstm-R, detector: pointpillars, region: sr, class: Pedestrian, paper: -1.8}
      - {experiment: mstm-L-voxel-f8-RL-f16-R, baseline: sstm-R, detector: pointpillars, region: sr, class: Cyclist, paper: -7.7}

  - claim: lidar-pretrain-radar-mr-improves
    section: "Sec. 4.3"
    quote: "In contrast, the MR bin is improved for all thin-out methods."
    expects: gain
    combine: all
    note: "Table 2. Also encodes the next sentences: 'The best performance is achieved by utilizing the random thin-out strategy. It performs especially well for pedestrians and cyclists in the mid-range' (random vs knn/voxel chains, random Ped/Cyc MR vs baseline) and knn/voxel 'perform better in the short and mid-range for the car class'."
    parts:
      - {experiment: mstm-L-random-f8-RL-f16-R, baseline: sstm-R, detector: pointpillars, region: mr, class: mAP, paper: 4.2}
      - {experiment: mstm-L-knn-f8-RL-f16-R, baseline: sstm-R, detector: pointpillars, region: mr, class: mAP, paper: 2.1}
      - {experiment: mstm-L-voxel-f8-RL-f16-R, baseline: sstm-R, detector: pointpillars, region: mr, class: mAP, paper: 2.4}
      - {experiment: mstm-L-random-f8-RL-f16-R, baseline: mstm-L-knn-f8-RL-f16-R, detector: pointpillars, region: sr, class: mAP, paper: 0.7}
      - {experiment: mstm-L-random-f8-RL-f16-R, baseline: mstm-L-knn-f8-RL-f16-R, detector: pointpillars, region: mr, class: mAP, paper: 2.1}
      - {experiment: mstm-L-random-f8-RL-f16-R, baseline: mstm-L-voxel-f8-RL-f16-R, detector: pointpillars, region: sr, class: mAP, paper: 2.3}
      - {experiment: mstm-L-random-f8-RL-f16-R, baseline: mstm-L-voxel-f8-RL-f16-R, detector: pointpillars, region: mr, class: mAP, paper: 1.8}
      - {experiment: mstm-L-random-f8-RL-f16-R, baseline: sstm-R, detector: pointpillars, region: mr, class: Pedestrian, paper: 2.4}
      - {experiment: mstm-L-random-f8-RL-f16-R, baseline: sstm-R, detector: pointpillars, region: mr, class: Cyclist, paper: 8.7}
      - {experiment: mstm-L-knn-f8-RL-f16-R, baseline: sstm-R, detector: pointpillars, region: sr, class: Car, paper: 0.4}
      - {experiment: mstm-L-knn-f8-RL-f16-R, baseline: sstm-R, detector: pointpillars, region: mr, class: Car, paper: 5.1}
      - {experiment: mstm-L-voxel-f8-RL-f16-R, baseline: sstm-R, detector: pointpillars, region: sr, class: Car, paper: 1.8}
      - {experiment: mstm-L-voxel-f8-RL-f16-R, baseline: sstm-R, detector: pointpillars, region: mr, class: Car, paper: 4.9}

  - claim: mixed-pretrain-hurts-random-chain
    section: "Sec. 4.3"
    quote: "The overall performance for the random thinned-out lidar point cloud is worse with the mixed point cloud than when only considering the lidar point cloud."
    expects: loss
    combine: all
    note: "Table 2: RL^MSTM_{rand}->R vs L^MSTM_{rand}->R. The last part encodes the later 'but is limited in the mid-range, getting surpassed by the MSTM with random thin-out' (RL^MSTM_{vox}->R vs L^MSTM_{rand}->R in MR, the only random MSTM above it)."
    parts:
      - {experiment: mstm-RL-random-f16-R, baseline: mstm-L-random-f8-RL-f16-R, detector: pointpillars, region: sr, class: mAP, paper: -0.8}
      - {experiment: mstm-RL-random-f16-R, baseline: mstm-L-random-f8-RL-f16-R, detector: pointpillars, region: mr, class: mAP, paper: -1.2}
      - {experiment: mstm-RL-voxel-f16-R, baseline: mstm-L-random-f8-RL-f16-R, detector: pointpillars, region: mr, class: mAP, paper: -0.7}

  - claim: mixed-random-chain-cyclist-mr
    section: "Sec. 4.3"
    quote: "One consistent aspect is the good performance of the cyclists in the mid-range, which still surpasses all other methods, excluding L^MSTM_{1-1/16 / ra}."
    expects: gain
    combine: all
    note: "Table 2, Cyclist MR of RL^MSTM_{rand}->R against every other row except L^MSTM_{rand}->R."
    parts:
      - {experiment: mstm-RL-random-f16-R, baseline: sstm-R, detector: pointpillars, region: mr, class: Cyclist, paper: 7.1}
      - {experiment: mstm-RL-random-f16-R, baseline: mstm-L-knn-f8-RL-f16-R, detector: pointpillars, region: mr, class: Cyclist, paper: 5.6}
      - {experiment: mstm-RL-random-f16-R, baseline: mstm-L-voxel-f8-RL-f16-R, detector: pointpillars, region: mr, class: Cyclist, paper: 6.6}
      - {experiment: mstm-RL-random-f16-R, baseline: mstm-RL-knn-f16-R, detector: pointpillars, region: mr, class: Cyclist, paper: 5.4}
      - {experiment: mstm-RL-random-f16-R, baseline: mstm-RL-voxel-f16-R, detector: pointpillars, region: mr, class: Cyclist, paper: 3.4}

  - claim: mixed-pretrain-helps-knn-voxel-voxel-best
    section: "Sec. 4.3"
    quote: "However, the k-nearest neighbor and voxel-based thin-out strategies perform better with the mixed point cloud. The voxel-based thin-out strategy achieves the best performance."
    expects: gain
    combine: all
    note: "Table 2: RL^MSTM vs L^MSTM chains (->R) for knn and voxel in SR and MR; RL^MSTM_{vox}->R best in SR against every other MSTM row and, per 'It performs best on objects in SR, mainly due to its outstanding performance in detecting cyclists', best Cyclist SR (vs the second best, RL^MSTM_{knn}->R)."
    parts:
      - {experiment: mstm-RL-knn-f16-R, baseline: mstm-L-knn-f8-RL-f16-R, detector: pointpillars, region: sr, class: mAP, paper: 2.5}
      - {experiment: mstm-RL-knn-f16-R, baseline: mstm-L-knn-f8-RL-f16-R, detector: pointpillars, region: mr, class: mAP, paper: 0.7}
      - {experiment: mstm-RL-voxel-f16-R, baseline: mstm-L-voxel-f8-RL-f16-R, detector: pointpillars, region: sr, class: mAP, paper: 5.6}
      - {experiment: mstm-RL-voxel-f16-R, baseline: mstm-L-voxel-f8-RL-f16-R, detector: pointpillars, region: mr, class: mAP, paper: 1.1}
      - {experiment: mstm-RL-voxel-f16-R, baseline: mstm-RL-knn-f16-R, detector: pointpillars, region: sr, class: mAP, paper: 1.5}
      - {experiment: mstm-RL-voxel-f16-R, baseline: mstm-RL-random-f16-R, detector: pointpillars, region: sr, class: mAP, paper: 4.1}
      - {experiment: mstm-RL-voxel-f16-R, baseline: mstm-L-random-f8-RL-f16-R, detector: pointpillars, region: sr, class: mAP, paper: 3.3}
      - {experiment: mstm-RL-voxel-f16-R, baseline: mstm-RL-knn-f16-R, detector: pointpillars, region: sr, class: Cyclist, paper: 4.4}

  - claim: mstm-voxel-radar-gain
    section: "Sec. 4.3"
    quote: "The MSTM with voxel-based thin-out can increase the object detection performance on the radar point cloud by 3 percentage points in the SR and 3.5 percentage points in the MR."
    expects: gain
    combine: all
    note: "Table 2, RL^MSTM_{1-1/16/vox}->R vs R^SSTM. Also the Conclusion's 'The MSTM with voxel-based thin-out performs the best overall and can improve detection performance by up to 3.5 percentage points.'"
    parts:
      - {experiment: mstm-RL-voxel-f16-R, baseline: sstm-R, detector: pointpillars, region: sr, class: mAP, paper: 3.0}
      - {experiment: mstm-RL-voxel-f16-R, baseline: sstm-R, detector: pointpillars, region: mr, class: mAP, paper: 3.5}

  - claim: mixed-full-teacher-best
    section: "Sec. 4.4"
    quote: "It can be observed that, as expected, the mixed radar and lidar point cloud performs the best, only being surpassed by RL^SSTM_{1/4 / knn} on the cyclist class in short range."
    expects: gain
    combine: all
    note: "Table 3 (teachers, each evaluated on its own data configuration): RL^SSTM_1 vs the other teachers in mAP, and the stated exception encoded as RL^SSTM_{1/4/knn} minus RL^SSTM_1 on Cyclist SR."
    parts:
      - {experiment: sstm-RL-f1, baseline: sstm-L-f1, detector: pointpillars, region: sr, class: mAP, paper: 5.1}
      - {experiment: sstm-RL-f1, baseline: sstm-L-f1, detector: pointpillars, region: mr, class: mAP, paper: 15.1}
      - {experiment: sstm-RL-f1, baseline: sstm-RL-random-f4, detector: pointpillars, region: sr, class: mAP, paper: 4.7}
      - {experiment: sstm-RL-f1, baseline: sstm-RL-random-f4, detector: pointpillars, region: mr, class: mAP, paper: 14.0}
      - {experiment: sstm-RL-f1, baseline: sstm-RL-knn-f4, detector: pointpillars, region: sr, class: mAP, paper: 2.7}
      - {experiment: sstm-RL-f1, baseline: sstm-RL-knn-f4, detector: pointpillars, region: mr, class: mAP, paper: 8.2}
      - {experiment: sstm-RL-f1, baseline: sstm-RL-voxel-f4, detector: pointpillars, region: sr, class: mAP, paper: 5.5}
      - {experiment: sstm-RL-f1, baseline: sstm-RL-voxel-f4, detector: pointpillars, region: mr, class: mAP, paper: 5.8}
      - {experiment: sstm-RL-knn-f4, baseline: sstm-RL-f1, detector: pointpillars, region: sr, class: Cyclist, paper: 1.0}

  - claim: teacher-init-improves-student
    section: "Sec. 4.4"
    quote: "Just the initialization of the student network with the teacher's weights already results in a performance benefit in the SR with RL^SSTM_1 and RL^SSTM_{1/4 / rand} as teachers and in the MR with all teachers."
    expects: gain
    combine: all
    note: "Table 4 'Init only' vs R^SSTM. Also covers 'Overall, initializing the student with the teacher's parameters yields good performance' and the Conclusion's 'initializing the student with the teacher's parameters, especially a teacher trained on mixed lidar and radar data, can improve the object detection performance on radar-only data'."
    parts:
      - {experiment: kd-RL-f1-init, baseline: sstm-R, detector: pointpillars, region: sr, class: mAP, paper: 2.3}
      - {experiment: kd-RL-random-f4-init, baseline: sstm-R, detector: pointpillars, region: sr, class: mAP, paper: 2.3}
      - {experiment: kd-L-f1-init, baseline: sstm-R, detector: pointpillars, region: mr, class: mAP, paper: 1.6}
      - {experiment: kd-RL-f1-init, baseline: sstm-R, detector: pointpillars, region: mr, class: mAP, paper: 2.9}
      - {experiment: kd-RL-random-f4-init, baseline: sstm-R, detector: pointpillars, region: mr, class: mAP, paper: 2.3}
      - {experiment: kd-RL-knn-f4-init, baseline: sstm-R, detector: pointpillars, region: mr, class: mAP, paper: 2.7}
      - {experiment: kd-RL-voxel-f4-init, baseline: sstm-R, detector: pointpillars, region: mr, class: mAP, paper: 3.4}

  - claim: mstm-beats-teacher-init
    section: "Sec. 4.4"
    quote: "This is overall only surpassed by the RL^MSTM_{1-1/16 / vox} -> R showing that the MSTM is substantially better than a simple initialization."
    expects: gain
    combine: all
    note: "RL^MSTM_{vox}->R (Table 2) vs the best init-only students of Table 4: RL^SSTM_1 and RL^SSTM_{1/4/rand} (SR 39.0), RL^SSTM_{1/4/vox} (MR 15.3)."
    parts:
      - {experiment: mstm-RL-voxel-f16-R, baseline: kd-RL-f1-init, detector: pointpillars, region: sr, class: mAP, paper: 0.7}
      - {experiment: mstm-RL-voxel-f16-R, baseline: kd-RL-f1-init, detector: pointpillars, region: mr, class: mAP, paper: 0.6}
      - {experiment: mstm-RL-voxel-f16-R, baseline: kd-RL-random-f4-init, detector: pointpillars, region: sr, class: mAP, paper: 0.7}
      - {experiment: mstm-RL-voxel-f16-R, baseline: kd-RL-voxel-f4-init, detector: pointpillars, region: mr, class: mAP, paper: 0.1}

  - claim: label-kd-needs-strong-teacher
    section: "Sec. 4.4"
    quote: "For label-KD, the best-performing models are the ones where the teacher performs the best."
    expects: gain
    combine: all
    note: "Label-KD students of the full-lidar teachers (L^SSTM_1, named next by the paper, and RL^SSTM_1, the best teacher of Table 3) vs those of the 1/4-thinned RL teachers, SR (Table 4). Doubt: the text calls L^SSTM_1->R^lab the best and 'only surpassed by RL^SSTM_{1/4/knn}->R^lab in the MR', but Table 4 has RL^SSTM_1->R^lab higher in SR and RL^SSTM_{1/4/vox}->R^lab (14.3), not knn (10.9), highest in MR; MR is therefore left out."
    parts:
      - {experiment: kd-L-f1-label, baseline: kd-RL-random-f4-label, detector: pointpillars, region: sr, class: mAP, paper: 2.6}
      - {experiment: kd-L-f1-label, baseline: kd-RL-knn-f4-label, detector: pointpillars, region: sr, class: mAP, paper: 2.8}
      - {experiment: kd-L-f1-label, baseline: kd-RL-voxel-f4-label, detector: pointpillars, region: sr, class: mAP, paper: 1.3}
      - {experiment: kd-RL-f1-label, baseline: kd-RL-random-f4-label, detector: pointpillars, region: sr, class: mAP, paper: 4.8}
      - {experiment: kd-RL-f1-label, baseline: kd-RL-knn-f4-label, detector: pointpillars, region: sr, class: mAP, paper: 5.0}
      - {experiment: kd-RL-f1-label, baseline: kd-RL-voxel-f4-label, detector: pointpillars, region: sr, class: mAP, paper: 3.5}

  - claim: label-kd-weak-teacher-no-benefit
    section: "Sec. 4.4"
    quote: "For worse-performing teachers, using label-KD loss does not result in a performance benefit due to it replacing the ground truth label loss."
    expects: loss
    combine: all
    note: "Label-KD students of the 1/4-thinned RL teachers vs R^SSTM in SR (Table 4), where all three are below the baseline; 'does not result in a benefit' encoded as loss. MR is left out (paper: +0.3, -1.0, +2.4, no consistent sign)."
    parts:
      - {experiment: kd-RL-random-f4-label, baseline: sstm-R, detector: pointpillars, region: sr, class: mAP, paper: -2.7}
      - {experiment: kd-RL-knn-f4-label, baseline: sstm-R, detector: pointpillars, region: sr, class: mAP, paper: -2.9}
      - {experiment: kd-RL-voxel-f4-label, baseline: sstm-R, detector: pointpillars, region: sr, class: mAP, paper: -1.4}

  - claim: feature-kd-with-mixed-teacher
    section: "Sec. 4.4"
    quote: "Overall, initializing the student with the teacher's parameters yields good performance, with further enhancements primarily achievable through feature-KD with a teacher trained on mixed radar + lidar data."
    expects: gain
    combine: all
    note: "Feature-KD on top of init for the RL^SSTM_{1/4/vox} teacher (the feature-KD configuration carried to DSVT-P/Voxel R-CNN), SR and MR; plus 'Feature-KD requires a teacher who learns features from radar data. This is observable in the SR performance of models, where the teacher is trained on mixed radar + lidar data.' as RL-teacher feature students vs the L^SSTM_1 feature student in SR. The init half of the sentence is tested in teacher-init-improves-student. Also the Conclusion's 'with further enhancement primarily achieved by utilizing feature-KD'. Table 4."
    parts:
      - {experiment: kd-RL-voxel-f4-feature, baseline: kd-RL-voxel-f4-init, detector: pointpillars, region: sr, class: mAP, paper: 1.9}
      - {experiment: kd-RL-voxel-f4-feature, baseline: kd-RL-voxel-f4-init, detector: pointpillars, region: mr, class: mAP, paper: 0.5}
      - {experiment: kd-RL-f1-feature, baseline: kd-L-f1-feature, detector: pointpillars, region: sr, class: mAP, paper: 4.3}
      - {experiment: kd-RL-random-f4-feature, baseline: kd-L-f1-feature, detector: pointpillars, region: sr, class: mAP, paper: 4.6}
      - {experiment: kd-RL-knn-f4-feature, baseline: kd-L-f1-feature, detector: pointpillars, region: sr, class: mAP, paper: 1.8}
      - {experiment: kd-RL-voxel-f4-feature, baseline: kd-L-f1-feature, detector: pointpillars, region: sr, class: mAP, paper: 2.3}

  - claim: logit-kd-mixed-full-teacher
    section: "Sec. 4.4"
    quote: "Logit-KD works well on teacher datasets which closely resemble the radar point cloud and perform well on the teacher set. This results in good performance of RL^SSTM_1 -> R^log."
    expects: gain
    combine: all
    note: "Table 4: RL^SSTM_1->R^log vs R^SSTM and vs the logit student of the lidar-only teacher L^SSTM_1."
    parts:
      - {experiment: kd-RL-f1-logit, baseline: sstm-R, detector: pointpillars, region: sr, class: mAP, paper: 2.5}
      - {experiment: kd-RL-f1-logit, baseline: sstm-R, detector: pointpillars, region: mr, class: mAP, paper: 1.6}
      - {experiment: kd-RL-f1-logit, baseline: kd-L-f1-logit, detector: pointpillars, region: sr, class: mAP, paper: 6.4}
      - {experiment: kd-RL-f1-logit, baseline: kd-L-f1-logit, detector: pointpillars, region: mr, class: mAP, paper: 0.9}

  - claim: teacher-thinout-random-sr-voxel-mr
    section: "Sec. 4.4"
    quote: "Random sampling results in good performance in the SR, while voxel-based sampling results in good MR performance."
    expects: gain
    combine: all
    note: "Students of teacher RL^SSTM_{1/4/rand} vs RL^SSTM_{1/4/vox} in SR, and the reverse in MR, for init, logit and feature (Table 4; label and joint left out, where label SR goes the other way, -1.3)."
    parts:
      - {experiment: kd-RL-random-f4-init, baseline: kd-RL-voxel-f4-init, detector: pointpillars, region: sr, class: mAP, paper: 3.8}
      - {experiment: kd-RL-random-f4-logit, baseline: kd-RL-voxel-f4-logit, detector: pointpillars, region: sr, class: mAP, paper: 3.3}
      - {experiment: kd-RL-random-f4-feature, baseline: kd-RL-voxel-f4-feature, detector: pointpillars, region: sr, class: mAP, paper: 2.3}
      - {experiment: kd-RL-voxel-f4-init, baseline: kd-RL-random-f4-init, detector: pointpillars, region: mr, class: mAP, paper: 1.1}
      - {experiment: kd-RL-voxel-f4-logit, baseline: kd-RL-random-f4-logit, detector: pointpillars, region: mr, class: mAP, paper: 1.7}
      - {experiment: kd-RL-voxel-f4-feature, baseline: kd-RL-random-f4-feature, detector: pointpillars, region: mr, class: mAP, paper: 4.0}

  - claim: dsvt-mstm-and-init-gain
    section: "Sec. 4.5"
    quote: "Initializing the student with the teacher's weights and the MSTM led to a performance benefit."
    expects: gain
    combine: all
    note: "DSVT-P table: RL^MSTM_{vox}->R and RL^SSTM_{1/4/vox}->R vs R^SSTM. Also 'Similar effects, as observed for PointPillars, are seen on DSVT-P.' and the Abstract's 'applicability to other 3D object detection networks without altering their architecture, as we show by analyzing it on two different object detectors' (with voxel-rcnn-mstm-and-init-gain)."
    parts:
      - {experiment: mstm-RL-voxel-f16-R, baseline: sstm-R, detector: dsvt_p, region: sr, class: mAP, paper: 3.2}
      - {experiment: mstm-RL-voxel-f16-R, baseline: sstm-R, detector: dsvt_p, region: mr, class: mAP, paper: 2.6}
      - {experiment: kd-RL-voxel-f4-init, baseline: sstm-R, detector: dsvt_p, region: sr, class: mAP, paper: 0.5}
      - {experiment: kd-RL-voxel-f4-init, baseline: sstm-R, detector: dsvt_p, region: mr, class: mAP, paper: 0.2}

  - claim: dsvt-feature-kd-no-gain
    section: "Sec. 4.5"
    quote: "However, contrary to PointPillars, the KD approach does not contribute to any improvements for DSVT-P."
    expects: loss
    combine: all
    note: "DSVT-P table: feature-KD student vs the init-only student of the same teacher RL^SSTM_{1/4/vox}; 'does not contribute to any improvements' encoded as loss since the paper's differences are clearly negative."
    parts:
      - {experiment: kd-RL-voxel-f4-feature, baseline: kd-RL-voxel-f4-init, detector: dsvt_p, region: sr, class: mAP, paper: -4.1}
      - {experiment: kd-RL-voxel-f4-feature, baseline: kd-RL-voxel-f4-init, detector: dsvt_p, region: mr, class: mAP, paper: -1.9}

  - claim: voxel-rcnn-mstm-and-init-gain
    section: "Supp. D"
    quote: "Initializing the student with the teacher's weights as well as the MSTM results in a performance benefit, while the KD approach only contributes to minor improvements."
    expects: gain
    combine: all
    note: "Voxel R-CNN table vs R^SSTM; also 'The results coincide with the results on PointPillars.' Init is tested in SR only: in MR the paper itself has -0.1 (14.5 vs 14.6). The 'minor improvements' clause is voxel-rcnn-feature-kd-minor."
    parts:
      - {experiment: mstm-RL-voxel-f16-R, baseline: sstm-R, detector: voxel_rcnn, region: sr, class: mAP, paper: 1.0}
      - {experiment: mstm-RL-voxel-f16-R, baseline: sstm-R, detector: voxel_rcnn, region: mr, class: mAP, paper: 0.5}
      - {experiment: kd-RL-voxel-f4-init, baseline: sstm-R, detector: voxel_rcnn, region: sr, class: mAP, paper: 1.8}

  - claim: voxel-rcnn-feature-kd-minor
    section: "Supp. D"
    quote: "while the KD approach only contributes to minor improvements."
    expects: gain
    combine: all
    note: "Feature-KD vs init-only student of teacher RL^SSTM_{1/4/vox} on Voxel R-CNN in SR (+0.5); MR is left out (paper -0.4). The effect is small ('minor'), so a gain may not be separable from seed noise."
    parts:
      - {experiment: kd-RL-voxel-f4-feature, baseline: kd-RL-voxel-f4-init, detector: voxel_rcnn, region: sr, class: mAP, paper: 0.5}
