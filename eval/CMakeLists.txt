# Everything between the metrics and the service, one library per concern, lowest first: a
# folder links only the ones listed before it (see docs/ARCHITECTURE.md).
add_subdirectory(formats)    # rio10_formats: every file format's reader and writer
add_subdirectory(dataset)    # rio10_dataset: benchmark definition, dataset tree, depth maps
add_subdirectory(scoring)    # rio10_scoring: camera, object and retrieval scoring, reports
add_subdirectory(stats)      # rio10_stats: the stats.txt pipeline
add_subdirectory(synth)      # rio10_synth: the synthetic RIO10-format world
add_subdirectory(baselines)  # rio10_baselines: the PnP and retrieval baselines
add_subdirectory(cli_grammar)  # rio10_cli_grammar: the option rules every verb shares
add_subdirectory(cli)        # rio10_eval_cli: the offline verbs
