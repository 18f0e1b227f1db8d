# relight-testexec: runs graphs of toy stages with the real executor and cache (used by
# tests/e2e/executor_*.sh, which find it beside relight-pipeline in bin/).
add_executable(relight-testexec testexec.cpp)
target_link_libraries(relight-testexec PRIVATE relight_core)
