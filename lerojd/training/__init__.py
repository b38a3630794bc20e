"""The training engine and what it is configured and resumed with: the train config, the one-cycle schedule,
the weight EMA, checkpoints and the hand-over of test results."""
