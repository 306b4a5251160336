# Trials and the user study: run one trial in lockstep, run the protocol over worker
# processes, compute the SPEC §5 metrics and write the results and the report.
sa_add_library(NAME study
  SOURCES src/trial_runner.cpp src/protocol.cpp src/metrics.cpp src/study_runner.cpp src/report.cpp
  PUBLIC_DEPS sa::runtime sa::catalog)
