# eval: metrics, the results folder (writer and reader), reports, run
# comparison and parameter sweeps. Add sources to the list that owns them.

# The suite's sources (report, compare, sweep and their JSON/results readers).
set(eval_suite_sources json.cc results_io.cc compare.cc sweep.cc report.cc)
# The lead's sources (metrics, results writer): add them here.
set(eval_run_sources)
# Extra dependencies (e.g. mkpose_pipeline once the results writer needs it).
set(eval_extra_deps)
if(TARGET mkpose_io)  # the run side needs io; the suite side builds without it
  list(APPEND eval_run_sources metrics.cc results_writer.cc)
  list(APPEND eval_extra_deps mkpose_io)
endif()
if(TARGET mkpose_pipeline)  # mkpose run: the streaming pass through the pipeline
  list(APPEND eval_run_sources run_sequence.cc)
  list(APPEND eval_extra_deps mkpose_pipeline)
endif()

mkpose_module(eval
  SOURCES ${eval_suite_sources} ${eval_run_sources} ${MKPOSE_EVAL_EXTRA_SOURCES}
  DEPS mkpose_geometry mkpose_util ${eval_extra_deps})

# report.cc's last fallback for finding scripts/plots.py (see FindScriptsDir).
target_compile_definitions(mkpose_eval PRIVATE MKPOSE_EVAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
