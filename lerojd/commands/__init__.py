"""One module per `lerojd <stage>` subcommand: `add_args(parser)` + `main(args)`, logic lives elsewhere."""
