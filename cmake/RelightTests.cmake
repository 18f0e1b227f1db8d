include(/usr/lib/cmake/doctest/doctest.cmake)

# Real third-party data lives beside the checkout in ../shared/data on the developers' and CI's
# machines; tests that need it skip (and say so) where it is absent.
get_filename_component(_shared ${CMAKE_SOURCE_DIR}/../shared/data ABSOLUTE)
set(RELIGHT_SHARED_DATA ${_shared} CACHE PATH "Folder of real test data (optional)")

# `unit_tests` builds every unit-test binary (the sanitizer build needs nothing else).
add_custom_target(unit_tests)

function(relight_unit_tests area lib)
  file(GLOB _src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/${area}/*.cpp)
  if(NOT _src)
    return()
  endif()
  add_executable(test_${area} ${_src} $<TARGET_OBJECTS:relight_doctest_main>)
  add_dependencies(unit_tests test_${area})
  target_link_libraries(test_${area} PRIVATE ${lib} doctest::doctest relight_options)
  target_compile_definitions(test_${area} PRIVATE
    RELIGHT_SHARED_DATA="${RELIGHT_SHARED_DATA}"
    RELIGHT_TEST_DATA="${CMAKE_SOURCE_DIR}/tests/data")
  # A ctest entry runs its test case through --test-case=NAME: a name that does not come
  # through intact (a ';' splits it, as a CMake list) would run no test case and pass. Such an
  # entry fails instead (doctest prints "test cases: 0 |" when nothing ran).
  doctest_discover_tests(test_${area} TEST_PREFIX "unit.${area}." PROPERTIES LABELS unit
    FAIL_REGULAR_EXPRESSION "test cases: +0 [|]")
endfunction()
