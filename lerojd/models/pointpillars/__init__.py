"""PointPillars (VoD / OpenPCDet configuration, docs/pointpillars.md): its config (`config.ModelConfig`,
torch-free), its pillar feature net (`vfe`) and the detector (`detector.Detector`), built from lerojd.models.parts;
lerojd.models.registry names it `pointpillars`."""
