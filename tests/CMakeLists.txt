include(${CMAKE_SOURCE_DIR}/cmake/RelightTests.cmake)

# Unit tests: tests/unit/<area>/*.cpp become one doctest binary per area, registered with ctest
# one test case at a time (label "unit"). An area is tested against its own library only.
add_library(relight_doctest_main OBJECT ${CMAKE_CURRENT_SOURCE_DIR}/unit/doctest_main.cpp)
target_link_libraries(relight_doctest_main PUBLIC doctest::doctest relight_options)

relight_unit_tests(math     relight_math)
relight_unit_tests(io       relight_io)
relight_unit_tests(artifacts relight_artifacts)
relight_unit_tests(core     relight_core)
relight_unit_tests(manifest relight_manifest)
relight_unit_tests(stages   relight_stages)
relight_stage_table(test_stages GLOBS ${CMAKE_SOURCE_DIR}/src/stages/*.cpp)  # the area's own kinds
relight_unit_tests(synth    relight_synth)
relight_unit_tests(plan     relight_plan)
relight_unit_tests(author   relight_author)
relight_unit_tests(report   relight_report)
relight_stage_table(test_report GLOBS ${CMAKE_SOURCE_DIR}/src/stages/*.cpp)  # kinds whose outputs it finds
relight_unit_tests(edit     relight_edit)
relight_unit_tests(bench    relight_bench)
relight_unit_tests(cli      relight_cli)

# Test-only driver of the executor with toy stages (tests/exec/; used by e2e/executor_*.sh).
add_subdirectory(exec)

# libFuzzer harnesses (tests/fuzz/), only in the "fuzz" preset: they need clang's libFuzzer.
option(RELIGHT_FUZZ "Build the libFuzzer harnesses of tests/fuzz (clang++ only)" OFF)
if(RELIGHT_FUZZ)
  add_subdirectory(fuzz)
endif()

# End-to-end tests: tests/e2e/*.sh run the real executable (label "e2e").
file(GLOB _e2e CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/e2e/*.sh)
foreach(_t ${_e2e})
  get_filename_component(_n ${_t} NAME_WE)
  add_test(NAME e2e.${_n} COMMAND bash ${_t})
  set_tests_properties(e2e.${_n} PROPERTIES LABELS e2e
    ENVIRONMENT "RELIGHT_BIN=$<TARGET_FILE:relight-pipeline>;RELIGHT_SOURCE_DIR=${CMAKE_SOURCE_DIR};RELIGHT_SHARED_DATA=${RELIGHT_SHARED_DATA}")
endforeach()
