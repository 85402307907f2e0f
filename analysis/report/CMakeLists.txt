janus_add_library(NAME janus_report
  SRCS
    html_report.cc
    plot.cc
  PUBLIC_LINK_LIBS
    janus_core
)
