# Baseline place matchers (NetVLAD top-1, LoST-X, seq2single + layout check).
janus_add_library(NAME janus_baselines
  SRCS
    baselines.cc
    lostx.cc
  PUBLIC_LINK_LIBS
    janus_matcher
)
