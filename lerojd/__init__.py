"""lerojd: lidar at training time for radar-only 3D object detection (LEROjD), reproduced.

The package knows nothing of Snakemake: every pipeline stage is a pure core function plus a
`lerojd <stage>` subcommand (see `lerojd.cli`), and the workflow's rules only call those.
"""

__version__ = "0.1.0"
