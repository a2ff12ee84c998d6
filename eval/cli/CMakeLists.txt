# The offline verbs: options, one library call, an exit code.
rio10_library(eval_cli DEPS rio10_scoring rio10_stats rio10_synth rio10_baselines rio10_dataset
              rio10_formats rio10_render rio10_cli_grammar CLI11::CLI11 nlohmann_json::nlohmann_json)
