# The one I/O layer for text and JSON formats: frame ids, pose files, errors.txt, stats.txt,
# scene graphs, 3RScan annotations and object predictions.
rio10_library(formats DEPS rio10_metrics nlohmann_json::nlohmann_json)
