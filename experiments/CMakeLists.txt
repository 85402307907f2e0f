janus_add_library(NAME janus_experiments
  SRCS
    results_db.cc
  PUBLIC_LINK_LIBS
    janus_core
    janus_report
    SQLite::SQLite3
)
