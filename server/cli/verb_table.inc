// Every `rio10` verb, one line each, in the order of `rio10 --help`:
//   RIO10_VERB(module, "name", function, "summary")
// `module` is where the verb's code lives and what `rio10 name` loads (docs/ARCHITECTURE.md,
// "What loads when"): `executable` is rio10 itself (nothing beyond the C++ runtime);
// `core`, `render`, `baseline` and `server` are build/lib/rio10/librio10_MODULE_verbs.so,
// loaded on first use. A verb goes into the lightest module that holds everything it calls.
// Included by rio10_main.cc (names, summaries, modules) and by verb_module_entry.inc (each
// module's functions); declare the function in the verbs.h of its folder.
RIO10_VERB(executable, "version", rio10::RunVersion, "print the toolkit version")
RIO10_VERB(core, "validate", rio10::RunValidate, "check a pose file against a split: problems by line, coverage")
RIO10_VERB(render, "synth", rio10::RunSynth, "generate a synthetic RIO10 world (rooms, re-scans, renders, annotations)")
RIO10_VERB(baseline, "baseline", rio10::RunBaseline, "baseline re-localizers (image retrieval, ORB + PnP) writing a pose file")
RIO10_VERB(render, "render", rio10::RunRender, "render depth, colour, instance ids and visibility of a mesh for poses")
RIO10_VERB(core, "retrieval", rio10::RunRetrieval, "scene retrieval top-1/3/5 of 3DSSG scene graphs (3D-3D or 2D-3D)")
RIO10_VERB(render, "objects", rio10::RunObjects, "object instance re-localization recall, symmetry- and look-alike-aware")
RIO10_VERB(render, "stats", rio10::RunStats, "regenerate stats.txt: scene change, frame difficulty, pose novelty")
RIO10_VERB(core, "eval", rio10::RunEval, "score camera re-localization predictions: DCRE, recall, filters, report")
RIO10_VERB(core, "compare", rio10::RunCompare, "several methods on one split: overlaid report, LaTeX/CSV/Markdown tables")
RIO10_VERB(core, "filters", rio10::RunFilters, "challenge filters of stats.txt: frame counts, per-filter e_f(0.15)")
RIO10_VERB(core, "merge", rio10::RunMerge, "merge per-sequence pose files into one, refusing conflicting duplicates")
RIO10_VERB(core, "sequences", rio10::RunSequences, "refine predictions over sequences of frames (thesis Fig. 8.7)")
RIO10_VERB(core, "pack-depth", rio10::RunPackDepth, "pack a split's depth maps into a checksummed lz4/zstd store for eval")
RIO10_VERB(server, "serve", rio10::RunServe, "run the leaderboard web service (API, pages, scoring workers)")
RIO10_VERB(server, "worker", rio10::RunWorker, "score queued leaderboard submissions beside `rio10 serve`")
RIO10_VERB(server, "admin", rio10::RunAdmin, "leaderboard accounts: add-user, reset-token, disable, set-password, list")
RIO10_VERB(server, "submit", rio10::RunSubmit, "upload a pose file to a leaderboard and wait for the score")
RIO10_VERB(server, "demo", rio10::RunDemo, "synthetic world, baselines, stats, reports and a local leaderboard in one go")
