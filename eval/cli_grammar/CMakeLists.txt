# The option rules every verb shares: exit codes, --quiet, --json, --split, --convention,
# --jobs, the pose-file positional, "did you mean" (docs/CLI.md).
rio10_library(cli_grammar DEPS rio10_dataset rio10_formats CLI11::CLI11)
