# Studies (docs/studies.md): a study file expanded into runs, run as child processes of the
# vismap binary, gathered for scripts/report.py, exported to GNU parallel and Slurm.
vismap_add_library(vismap_study
  SOURCES child_process.cc shared_features.cc study_export.cc study_file.cc study_report.cc study_runner.cc study_status.cc
  DEPS vismap_stages vismap_features vismap_datasets vismap_core)
