# Run at build time (cmake -P): writes OUTPUT from TEMPLATE with the output of
# `git describe --always --dirty` in SOURCE_DIR. configure_file leaves OUTPUT untouched when the
# text is unchanged, so only code_version.cpp recompiles, and only when the version changes.
find_program(GIT_EXECUTABLE git)
set(FRAGSIM_GIT_DESCRIBE "unknown")
if(GIT_EXECUTABLE)
  execute_process(
    COMMAND ${GIT_EXECUTABLE} describe --always --dirty
    WORKING_DIRECTORY ${SOURCE_DIR}
    OUTPUT_VARIABLE describe
    RESULT_VARIABLE status
    OUTPUT_STRIP_TRAILING_WHITESPACE
    ERROR_QUIET)
  if(status EQUAL 0 AND NOT describe STREQUAL "")
    set(FRAGSIM_GIT_DESCRIBE "${describe}")
  endif()
endif()
configure_file(${TEMPLATE} ${OUTPUT} @ONLY)
