# Areas, leaves first. A target may link only the areas listed before it (one-way deps).
relight_area(base   DEPS fmt::fmt)
relight_area(math   DEPS relight_base PkgConfig::OPENBLAS)
find_package(exiv2 REQUIRED)  # EXIF exposure data (io/exif.cpp: manifests, and before planning)
relight_area(io     DEPS relight_math opencv::core opencv::imgproc opencv::imgcodecs OpenEXR::OpenEXR exiv2lib PkgConfig::LIBRAW ZLIB::ZLIB)
relight_area(artifacts DEPS relight_io nlohmann_json::nlohmann_json)  # the files stages hand each other: types and read/write
relight_area(core   DEPS relight_base nlohmann_json::nlohmann_json PkgConfig::XXHASH spdlog::spdlog Threads::Threads)
relight_area(manifest DEPS relight_base relight_io yaml-cpp nlohmann_json::nlohmann_json)
target_compile_definitions(relight_manifest PRIVATE RELIGHT_SCHEMA_DIR="${CMAKE_SOURCE_DIR}/schemas")  # pipeline stage params are checked against the schema
relight_area(stages DEPS relight_artifacts relight_math relight_io nlohmann_json::nlohmann_json NLopt::nlopt opencv::photo spdlog::spdlog)
relight_area(synth  DEPS relight_artifacts relight_math relight_io relight_manifest relight_stages yaml-cpp nlohmann_json::nlohmann_json)
relight_area(plan   DEPS relight_core relight_manifest relight_stages relight_synth spdlog::spdlog)
relight_area(author DEPS relight_io relight_math relight_manifest)  # `init`: a capture manifest from a folder of photographs
relight_area(report DEPS relight_core relight_io relight_artifacts relight_stages nlohmann_json::nlohmann_json)  # report.html
relight_area(edit   DEPS relight_manifest relight_report yaml-cpp nlohmann_json::nlohmann_json)  # `edit`: the mask and light editor page
relight_area(bench  DEPS relight_core relight_manifest relight_artifacts relight_stages relight_synth relight_plan CLI11::CLI11 opencv::photo)  # `bench NAME`
relight_area(cli    DEPS relight_author relight_edit relight_plan relight_core relight_manifest relight_stages relight_synth relight_report relight_bench CLI11::CLI11 spdlog::spdlog)
# The table of stage kinds (the stages' and synth's truth), generated from the
# RELIGHT_STAGE_KIND markers of the stage files; the plan library owns it.
include(stage_table)
relight_stage_table(relight_plan GLOBS
  ${CMAKE_SOURCE_DIR}/src/stages/*.cpp ${CMAKE_SOURCE_DIR}/src/synth/*_stage.cpp)

add_executable(relight-pipeline ${CMAKE_SOURCE_DIR}/src/main.cpp)
target_link_libraries(relight-pipeline PRIVATE relight_cli)
