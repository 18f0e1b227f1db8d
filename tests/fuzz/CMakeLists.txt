# libFuzzer harnesses (configure preset "fuzz": clang++, every target instrumented with
# -fsanitize=fuzzer-no-link,address,undefined; these binaries link the libFuzzer driver).
# `cmake --build --preset fuzz` builds the `fuzz` target only: the harnesses, the libraries
# they need (base, math, io, manifest) and fuzz_make_seeds. scripts/fuzz runs them.
add_custom_target(fuzz)

function(relight_fuzzer name source lib)
  add_executable(fuzz_${name} ${CMAKE_CURRENT_SOURCE_DIR}/${source})
  target_link_libraries(fuzz_${name} PRIVATE ${lib} relight_options)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(fuzz_${name} PRIVATE ${ARGN})
  add_dependencies(fuzz fuzz_${name})
endfunction()

relight_fuzzer(capture_manifest  capture_manifest.cpp  relight_manifest)
relight_fuzzer(pipeline_manifest pipeline_manifest.cpp relight_manifest)
relight_fuzzer(schema_check      schema_check.cpp      relight_manifest)
relight_fuzzer(number_table      number_table.cpp      relight_io)
relight_fuzzer(array_blob        array_blob.cpp        relight_io)
foreach(_ext exr pfm hdr png tga tiff jpeg)
  relight_fuzzer(image_${_ext} image_reader.cpp relight_io RELIGHT_FUZZ_EXT="${_ext}")
endforeach()

# Writes the image and array seeds (one small file of each variant the writers and OpenCV can
# make, plus hand-built TGA and EXR variants) into a corpus folder: scripts/fuzz runs it.
add_executable(fuzz_make_seeds ${CMAKE_CURRENT_SOURCE_DIR}/make_seeds.cpp)
target_link_libraries(fuzz_make_seeds PRIVATE relight_io relight_options)
add_dependencies(fuzz fuzz_make_seeds)
