# Run at build time (cmake -P): writes OUT from IN with the current git commit; the file
# changes (and dependents rebuild) only when the commit changes.
execute_process(COMMAND git rev-parse --short=12 HEAD WORKING_DIRECTORY ${SRC_DIR}
  OUTPUT_VARIABLE JANUS_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT JANUS_GIT_COMMIT)
  set(JANUS_GIT_COMMIT "0000000")
endif()
execute_process(COMMAND git status --porcelain --untracked-files=no WORKING_DIRECTORY ${SRC_DIR}
  OUTPUT_VARIABLE dirty OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(dirty)
  set(JANUS_GIT_DIRTY "+dirty")
else()
  set(JANUS_GIT_DIRTY "")
endif()
configure_file(${IN} ${OUT} @ONLY)
