# Run at build time (cmake -P): writes OUTPUT from TEMPLATE with the version of the code that is
# compiled into the stages: the newest commit touching src/, stages/ or CMakeLists.txt, plus
# "-dirty" when those paths have uncommitted changes. A commit elsewhere (README, params/,
# pipeline/, tests/) leaves it unchanged, so it relinks nothing and leaves every artifact current.
# configure_file leaves OUTPUT untouched when the text is unchanged, so only code_version.cpp
# recompiles, and only when the version changes.
find_program(GIT_EXECUTABLE git)
set(FRAGSIM_GIT_DESCRIBE "unknown")
set(code_paths src stages CMakeLists.txt)
if(GIT_EXECUTABLE)
  execute_process(
    COMMAND ${GIT_EXECUTABLE} log -1 --format=%H -- ${code_paths}
    WORKING_DIRECTORY ${SOURCE_DIR}
    OUTPUT_VARIABLE commit
    RESULT_VARIABLE status
    OUTPUT_STRIP_TRAILING_WHITESPACE
    ERROR_QUIET)
  if(status EQUAL 0 AND NOT commit STREQUAL "")
    execute_process(
      COMMAND ${GIT_EXECUTABLE} status --porcelain --untracked-files=normal -- ${code_paths}
      WORKING_DIRECTORY ${SOURCE_DIR}
      OUTPUT_VARIABLE changes
      OUTPUT_STRIP_TRAILING_WHITESPACE
      ERROR_QUIET)
    string(SUBSTRING "${commit}" 0 12 commit)  # fixed length: the same in every clone
    set(FRAGSIM_GIT_DESCRIBE "${commit}")
    if(NOT changes STREQUAL "")
      set(FRAGSIM_GIT_DESCRIBE "${commit}-dirty")
    endif()
  endif()
endif()
configure_file(${TEMPLATE} ${OUTPUT} @ONLY)
