# Importers of real datasets onto the dataset layout (docs/dataset_format.md, "Importing").
janus_add_library(NAME janus_importers
  SRCS
    import_util.cc
    image_folders.cc
    synthia.cc
  PUBLIC_LINK_LIBS janus_core
  PRIVATE_LINK_LIBS janus_analysis janus_matcher)
