# The table of stage kinds, generated from the stage files: every file matched by GLOBS that
# holds a line starting `RELIGHT_STAGE_KIND(<name>)` (src/stages/stage.h) contributes kind
# <name>. Adding a stage means adding such a file; nothing else lists kinds.
#
#   relight_stage_table(<target> GLOBS <pattern>...)
#
# adds the generated stage_kinds()/find_stage_kind() (stages/stage.h) to <target>, which must
# link every library whose files the patterns match. The scan runs at build time (a new file
# is seen because the glob is CONFIGURE_DEPENDS, a changed marker because the files are
# dependencies of the generated source), and rewrites the table only when it changes.
function(relight_stage_table target)
  cmake_parse_arguments(A "" "" "GLOBS" ${ARGN})
  set(_script ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/stage_table_gen.cmake)
  file(GLOB _files CONFIGURE_DEPENDS ${A_GLOBS})
  list(SORT _files)
  set(_out ${CMAKE_CURRENT_BINARY_DIR}/${target}_stage_table.cpp)
  string(REPLACE ";" "|" _list "${_files}")
  add_custom_command(
    OUTPUT ${_out}
    COMMAND ${CMAKE_COMMAND} "-DFILES=${_list}" -DOUT=${_out} -P ${_script}
    DEPENDS ${_files} ${_script}
    COMMENT "Generating the stage-kind table of ${target}"
    VERBATIM)
  target_sources(${target} PRIVATE ${_out})
endfunction()
