# The LEROjD paper's published numbers (Palmer et al., "LEROjD: Lidar Extended Radar-Only Object Detection"),
# transcribed once from its LaTeX source; `label` names the table or figure each block comes from, and
# `paper_table` / `paper_caption` how a reader finds it in the paper (its number, or "supplementary table",
# and the first sentence of its caption, verbatim), which the `*_vs_paper` companions print.
# tests/report/test_paper_numbers.py checks every number against the verbatim excerpt of that source in
# tests/support/data/lerojd_paper_excerpt.tex. Values are 3D AP in percent on the VoD test split (the official val
# set), VoD IoU 0.5 / 0.25 / 0.25; SR = 0-30 m, MR = 30-50 m; each the mean over 3 random initialisations.
# Rows are keyed by lerojd experiment ids (README, "Experiment ids").

# The column order of every table: [class, region] pairs; mAP is the mean over the three classes.
columns: [[mAP, sr], [mAP, mr], [Car, sr], [Car, mr], [Pedestrian, sr], [Pedestrian, mr], [Cyclist, sr], [Cyclist, mr]]

tables:
  table2_mstm_to_radar:
    label: tab:MSRadar
    paper_table: Table 2
    paper_caption: "3D object detection results on the VoD radar dataset trained using MSTM"
    caption: MSTM with a last radar-only step (L^MSTM_{1-1/16} -> R, RL^MSTM_{1-1/16} -> R) against R^SSTM
    rows:
      sstm-R: [36.7, 11.9, 45.2, 18.1, 17.1, 7.4, 47.7, 10.2]
      mstm-L-random-f8-RL-f16-R: [36.4, 16.1, 44.9, 20.0, 17.5, 9.8, 46.8, 18.9]
      mstm-L-knn-f8-RL-f16-R: [35.7, 14.0, 45.6, 23.2, 16.7, 7.1, 44.8, 11.7]
      mstm-L-voxel-f8-RL-f16-R: [34.1, 14.3, 47.0, 23.0, 15.3, 9.1, 40.0, 10.7]
      mstm-RL-random-f16-R: [35.6, 14.9, 44.1, 20.2, 17.8, 7.2, 44.9, 17.3]
      mstm-RL-knn-f16-R: [38.2, 14.7, 45.5, 23.9, 18.8, 8.2, 50.3, 11.9]
      mstm-RL-voxel-f16-R: [39.7, 15.4, 45.9, 22.5, 18.4, 9.7, 54.7, 13.9]
  table3_teachers:
    label: tab:PretrainingKD
    paper_table: Table 3
    paper_caption: "3D object detection results of the teacher with different training sets"
    caption: the KD teachers, each evaluated on the test set of its own data configuration
    rows:
      sstm-L-f1: [56.5, 30.0, 60.7, 42.4, 40.1, 19.5, 68.5, 28.1]
      sstm-RL-f1: [61.6, 45.1, 61.9, 46.5, 44.4, 34.0, 78.5, 54.8]
      sstm-RL-random-f4: [56.9, 31.1, 57.2, 32.4, 37.2, 21.3, 76.4, 39.5]
      sstm-RL-knn-f4: [58.9, 36.9, 54.4, 31.9, 43.0, 30.9, 79.5, 47.9]
      sstm-RL-voxel-f4: [56.1, 39.3, 60.1, 41.6, 32.8, 28.8, 75.5, 47.5]
  tableS_lidar_sstm_knn:
    label: tab:MSTM1
    paper_table: supplementary table
    paper_caption: 'Object detection results for all thin-out steps of $\text{L}^{\text{SSTM}}_{\text{knn}}$'
    caption: lidar-only SSTM at every thin-out step of knn sampling (supplementary)
    rows:
      sstm-L-f1: [56.3, 34.0, 59.8, 46.3, 42.2, 17.5, 66.7, 38.3]
      sstm-L-knn-f2: [55.5, 32.3, 59.5, 39.9, 40.4, 23.1, 66.7, 35.7]
      sstm-L-knn-f4: [53.9, 31.9, 54.4, 40.0, 36.7, 23.7, 70.5, 32.1]
      sstm-L-knn-f8: [51.1, 23.3, 53.6, 29.9, 35.1, 13.3, 64.5, 26.8]
      sstm-L-knn-f16: [42.9, 13.0, 50.0, 19.7, 28.4, 7.0, 50.2, 12.2]
      sstm-L-knn-f32: [35.4, 9.0, 43.6, 14.8, 24.3, 3.0, 38.4, 9.1]
      sstm-L-knn-f64: [27.7, 3.8, 32.9, 9.1, 20.6, 2.3, 29.7, 0.1]
      sstm-L-knn-f128: [26.2, 4.9, 39.0, 10.2, 15.0, 4.5, 24.5, 0.0]
      sstm-L-knn-f256: [21.9, 3.6, 33.2, 9.1, 14.9, 0.6, 17.6, 1.0]
  tableS_lidar_sstm_random:
    label: tab:MSTM3
    paper_table: supplementary table
    paper_caption: 'Object detection results for all thin-out steps of $\text{L}^{\text{SSTM}}_{\text{rand}}$'
    caption: lidar-only SSTM at every thin-out step of random sampling (supplementary)
    rows:
      sstm-L-f1: [56.3, 34.0, 59.8, 46.3, 42.2, 17.5, 66.7, 38.3]
      sstm-L-random-f2: [46.2, 21.2, 50.8, 35.4, 34.1, 9.8, 53.7, 18.3]
      sstm-L-random-f4: [44.5, 18.4, 53.5, 31.7, 32.5, 10.2, 47.5, 13.1]
      sstm-L-random-f8: [37.1, 12.2, 48.7, 17.0, 24.3, 9.1, 38.3, 10.5]
      sstm-L-random-f16: [28.0, 3.1, 38.6, 4.5, 21.0, 1.1, 24.3, 3.7]
      sstm-L-random-f32: [19.7, 3.8, 33.4, 9.1, 10.0, 1.5, 15.5, 0.7]
      sstm-L-random-f64: [12.2, 1.1, 21.1, 3.0, 3.7, 0.1, 11.7, 0.1]
      sstm-L-random-f128: [11.2, 1.3, 19.4, 3.0, 4.9, 0.1, 9.5, 0.8]
      sstm-L-random-f256: [10.8, 1.6, 14.1, 4.5, 9.1, 0.0, 9.1, 0.2]
  tableS_lidar_sstm_voxel:
    label: null
    caption: lidar-only SSTM at every thin-out step of voxel sampling (supplementary)
    # The source's supplementary text announces Tables MSTM1 to MSTM3 but holds only knn (tab:MSTM1) and
    # random (tab:MSTM3); no voxel table exists there. Its one published row is L_1, the full-lidar training that
    # heads every strategy's table (the same numbers in knn's and random's); the thinned rows stay '-'.
    rows_from: the L_1 row of the paper's supplementary knn and random tables (the same training heads every strategy's table; the paper publishes no voxel table)
    rows:
      sstm-L-f1: [56.3, 34.0, 59.8, 46.3, 42.2, 17.5, 66.7, 38.3]

  table4_kd:
    label: tab:KnowledgeDistillation
    paper_table: Table 4
    paper_caption: "3D object detection results on the VoD radar dataset utilizing the different KDs and teachers
      trained on different data configurations"
    caption: radar-only KD students (mAP) per teacher and KD method; R^SSTM as the reference
    # Rows are teachers (sstm-<dataset>), columns [KD variant, region]: the student kd-<dataset>-<variant>;
    # null where the source prints '-' (R^SSTM has no teacher: only its Init column).
    columns: [[init, sr], [init, mr], [logit, sr], [logit, mr], [feature, sr], [feature, mr], [label, sr],
              [label, mr], [joint, sr], [joint, mr]]
    rows:
      sstm-R: [36.7, 11.9, null, null, null, null, null, null, null, null]
      sstm-L-f1: [34.9, 13.5, 32.8, 12.6, 34.8, 13.6, 36.6, 13.7, 36.0, 13.5]
      sstm-RL-f1: [39.0, 14.8, 39.2, 13.5, 39.1, 13.8, 38.8, 13.7, 38.9, 12.7]
      sstm-RL-random-f4: [39.0, 14.2, 38.9, 11.6, 39.4, 11.8, 34.0, 12.2, 36.4, 12.3]
      sstm-RL-knn-f4: [34.8, 14.6, 37.2, 14.7, 36.6, 13.0, 33.8, 10.9, 32.9, 12.9]
      sstm-RL-voxel-f4: [35.2, 15.3, 35.6, 13.3, 37.1, 15.8, 35.3, 14.3, 32.9, 9.7]
  tableS_kd_per_class:
    label: tab:CMKD
    paper_table: supplementary table
    paper_caption: "Object detection results for all cross-modal KD methods"
    caption: every KD student per class (supplementary); the source lists Init, feature, logit, label, joint
    # Its mAP columns differ from Table 4's in three cells (L_1 -> R MR 13.6 vs 13.5, RL_1/4/vox -> R^log MR
    # 13.2 vs 13.3, RL_1/4/vox -> R^joint SR 32.8 vs 32.9): each table keeps the source's own numbers.
    rows:
      kd-L-f1-init: [34.9, 13.6, 43.9, 20.1, 16.9, 8.5, 43.9, 12.1]
      kd-L-f1-feature: [34.8, 14.1, 44.3, 21.7, 15.3, 7.0, 44.8, 13.7]
      kd-L-f1-logit: [32.8, 12.6, 42.9, 18.2, 16.0, 8.7, 39.6, 10.9]
      kd-L-f1-label: [36.6, 13.7, 46.0, 21.1, 18.5, 8.3, 45.4, 11.8]
      kd-L-f1-joint: [36.0, 13.5, 46.7, 20.6, 16.9, 8.7, 44.4, 11.3]
      kd-RL-f1-init: [39.0, 14.8, 44.5, 21.8, 19.6, 9.6, 52.8, 13.0]
      kd-RL-f1-feature: [39.1, 13.8, 44.0, 20.7, 19.6, 8.0, 53.8, 12.7]
      kd-RL-f1-logit: [39.2, 13.5, 44.1, 18.9, 19.8, 9.2, 53.9, 12.5]
      kd-RL-f1-label: [38.8, 13.7, 46.8, 20.9, 19.2, 8.1, 50.3, 12.2]
      kd-RL-f1-joint: [38.9, 12.7, 45.5, 21.2, 19.4, 8.9, 51.8, 7.9]
      kd-RL-random-f4-init: [39.0, 14.2, 47.6, 20.4, 18.3, 11.5, 51.0, 10.7]
      kd-RL-random-f4-feature: [39.4, 11.8, 49.2, 18.4, 18.2, 8.1, 50.7, 9.0]
      kd-RL-random-f4-logit: [38.9, 11.6, 45.9, 20.1, 18.0, 5.7, 52.8, 8.9]
      kd-RL-random-f4-label: [34.0, 12.2, 43.8, 19.2, 15.2, 5.0, 42.9, 12.3]
      kd-RL-random-f4-joint: [36.4, 12.3, 45.2, 19.1, 17.2, 7.7, 46.7, 10.1]
      kd-RL-knn-f4-init: [34.8, 14.6, 43.6, 20.5, 16.6, 9.9, 44.2, 13.4]
      kd-RL-knn-f4-feature: [36.6, 13.0, 43.9, 18.5, 18.1, 7.2, 47.8, 13.2]
      kd-RL-knn-f4-logit: [37.2, 14.7, 44.1, 21.2, 17.8, 7.9, 49.8, 15.0]
      kd-RL-knn-f4-label: [33.8, 10.9, 44.0, 19.8, 16.8, 5.8, 40.7, 7.2]
      kd-RL-knn-f4-joint: [32.9, 12.9, 42.9, 17.8, 14.8, 8.6, 41.0, 12.2]
      kd-RL-voxel-f4-init: [35.2, 15.3, 44.1, 17.6, 17.0, 8.6, 44.7, 19.6]
      kd-RL-voxel-f4-feature: [37.1, 15.8, 44.0, 21.1, 17.7, 11.3, 49.8, 14.7]
      kd-RL-voxel-f4-logit: [35.6, 13.2, 45.7, 20.0, 16.8, 7.6, 44.3, 12.1]
      kd-RL-voxel-f4-label: [35.3, 14.3, 44.4, 19.4, 16.3, 10.1, 45.3, 12.5]
      kd-RL-voxel-f4-joint: [32.8, 9.7, 46.2, 15.5, 14.0, 6.4, 38.4, 7.0]
  # The other two detectors (one table each; `detector` names the detector whose runs fill it). The source
  # labels both tab:VoxelRCNN, so `source_caption` is a phrase of the caption that tells them apart.
  table5_dsvt_p:
    label: tab:VoxelRCNN
    paper_table: Table 5
    paper_caption: "Radar-only detection performance utilizing DSVT-P as an object detector"
    source_caption: utilizing DSVT-P
    detector: dsvt_p
    detector_name: DSVT-P
    rows:
      sstm-R: [38.3, 13.0, 42.5, 20.2, 21.9, 12.3, 50.5, 6.6]
      mstm-RL-voxel-f16-R: [41.5, 15.6, 47.8, 23.6, 24.5, 11.0, 52.3, 12.4]
      kd-RL-voxel-f4-init: [38.8, 13.2, 44.9, 18.8, 23.3, 11.2, 48.2, 9.7]
      kd-RL-voxel-f4-feature: [34.7, 11.3, 44.0, 8.8, 20.5, 2.8, 39.7, 12.7]
  tableS_voxel_rcnn:
    label: tab:VoxelRCNN
    paper_table: supplementary table
    paper_caption: "Radar-only detection performance utilizing Voxel R-CNN as an object detector"
    source_caption: utilizing Voxel R-CNN
    detector: voxel_rcnn
    detector_name: Voxel R-CNN
    rows:
      sstm-R: [36.7, 14.6, 43.2, 18.7, 20.1, 10.2, 46.7, 14.7]
      mstm-RL-voxel-f16-R: [37.7, 15.1, 44.6, 19.6, 22.3, 10.4, 46.2, 15.2]
      kd-RL-voxel-f4-init: [38.5, 14.5, 44.1, 20.5, 22.9, 9.1, 48.5, 13.9]
      kd-RL-voxel-f4-feature: [39.0, 14.1, 44.3, 19.3, 23.3, 9.3, 49.3, 13.8]

figures:
  fig3_mstm_vs_sstm:
    label: fig:MultistageLidarRadar
    # "mAP (3D IoU)"; the paper does not name the region. Its L_1 value (49.0) lies between the SR (56.3)
    # and MR (34.0) of the supplementary tables, as the entire annotated area would; we draw it as `entire`.
    region: entire
    fractions: [1, 2, 4, 8, 16, 32, 64, 128, 256]
    # panels in the paper's order (knn, random, voxel); curves as drawn: blue dashed L^MSTM, red dashed
    # L^SSTM, blue solid RL^MSTM, red solid RL^SSTM
    curves:
      knn:
        L-mstm: [49.0152341518965, 48.5626125418712, 47.428648856401, 41.7267483589583, 31.8778123613383, 25.6593493527414, 20.31754411805, 18.1547613027856, 15.7287748381563]
        L-sstm: [49.0961233864269, 48.7353802374612, 45.5892684769488, 39.7814737835273, 33.2137585869023, 24.4675295843483, 21.3394763822324, 19.1445935535033, 13.973620019562]
        RL-mstm: [55.4115953353942, 53.8628141454491, 52.4575695353653, 48.980713470532, 43.2204931616751, 38.5069914460731, 35.4208624682231, 34.3450749768566, 31.9534891077711]
        RL-sstm: [55.4115953353942, 53.2657746372965, 50.7167432537052, 44.5977392487042, 40.9496949268843, 33.9680119989935, 30.0628130013616, 32.02241631968, 26.0399276852317]
      random:
        L-mstm: [49.0152341518965, 44.5771763188908, 33.2730132117119, 29.3202511422097, 21.5882376187349, 11.9168258150581, 12.9506105079289, 7.61924751067394, 9.09090909090909]
        L-sstm: [49.0152341518965, 38.9260483920233, 36.9627046154857, 27.2383192515014, 20.4222267789977, 13.862702950432, 9.16129940520188, 8.76080771249415, 9.27865718660698]
        RL-mstm: [55.4115953353942, 53.1093168649834, 50.7138818210022, 45.8808316464705, 43.0996500655043, 41.5150497535399, 39.1565700403941, 31.9544555914788, 31.7345079824083]
        RL-sstm: [55.4115953353942, 50.8902748902342, 50.2832179707, 45.9811323077411, 41.5793861243018, 36.8473509515172, 34.3311580664081, 33.9391644237016, 28.3159401358828]
      voxel:
        L-mstm: [49.0152341518965, 39.1311201191968, 38.1556646523994, 34.7898643889949, 34.1674499324709, 25.538152788466, 22.2817667623503, 14.8899669071067, 12.436646143097]
        L-sstm: [49.0152341518965, 41.9279531520783, 40.5459672621394, 36.4826657438761, 36.4826657438761, 28.4523479949822, 20.7058280572939, 15.869609306491, 10.1427253911505]
        RL-mstm: [55.4115953353942, 51.5240803419798, 51.620142506343, 50.1439078280698, 49.9258863638712, 48.4438068356283, 45.0005802984301, 40.7370833260943, 39.9606863189168]
        RL-sstm: [55.4115953353942, 50.5009873250004, 50.2689210222329, 49.5508661535463, 49.5508661535463, 47.0400379567974, 40.4438738386649, 36.3437913209506, 36.7258257948929]
