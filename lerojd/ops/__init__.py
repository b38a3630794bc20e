"""Tensor kernels shared by the detector and the evaluator (rotated BEV overlap, sparse convolution, RoI pooling);
`shapes` is torch-free."""
