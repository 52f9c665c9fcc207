# Writes msnav_version.h at every build (run with cmake -P), so results record the
# commit that was built, not the one that was configured. A tree with uncommitted
# changes to the tracked files the build reads (src/, CMakeLists.txt) is marked
# "-dirty"; other files (a study's journals in results/, docs) change no binary. The file is rewritten only when its
# text changes, so an unchanged commit rebuilds nothing.
#   -DSOURCE_DIR= -DTEMPLATE= -DOUTPUT= -DPROJECT_VERSION= -DMSNAV_ODE_VERSION=
#   -DMSNAV_YAML_CPP_VERSION= [-DFIXED_COMMIT=]   (FIXED_COMMIT: no .git, e.g. containers)
if(FIXED_COMMIT)
  set(MSNAV_GIT_COMMIT "${FIXED_COMMIT}")
else()
  execute_process(COMMAND git rev-parse --short=12 HEAD WORKING_DIRECTORY "${SOURCE_DIR}"
    OUTPUT_VARIABLE MSNAV_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0 OR NOT MSNAV_GIT_COMMIT)
    set(MSNAV_GIT_COMMIT "unknown")
  else()
    execute_process(COMMAND git status --porcelain --untracked-files=no -- src CMakeLists.txt WORKING_DIRECTORY "${SOURCE_DIR}"
      OUTPUT_VARIABLE changes OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
    if(changes)
      string(APPEND MSNAV_GIT_COMMIT "-dirty")
    endif()
  endif()
endif()
configure_file("${TEMPLATE}" "${OUTPUT}" @ONLY)
