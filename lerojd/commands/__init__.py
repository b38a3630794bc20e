"""One module per `lerojd <stage>` subcommand: `add_args(parser)` + `main(args)`, logic lives elsewhere."""

# Help texts of the options that several commands share (one name, one meaning across the commands).
DATA_ROOT_HELP = "the VoD root (view_of_delft_PUBLIC layout: the real dataset or the mini-VoD)"
