# Writes hf/version.hpp at every build, so the version line names the commit that was built, not
# the one CMake last configured; configure_file leaves the file (and so the rebuild) alone while
# the commit is the same. Called by the hf_version target with SOURCE, OUT and VERSION set.
execute_process(COMMAND git rev-parse --short HEAD WORKING_DIRECTORY ${SOURCE}
                OUTPUT_VARIABLE HF_GIT_HASH OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT HF_GIT_HASH)
  set(HF_GIT_HASH "unknown")
endif()
set(PROJECT_VERSION ${VERSION})
configure_file(${SOURCE}/common/version.hpp.in ${OUT} @ONLY)
