# The libFuzzer targets (docs/RELIABILITY.md): one per reader, each with a seed corpus in
# corpus/NAME. `make fuzz` builds them and runs each for FUZZ_SECONDS.
set(fuzz_targets scenario map config case checkpoint estimate_checkpoint episode_log regression)
foreach(name IN LISTS fuzz_targets)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_include_directories(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(fuzz_${name} PRIVATE mldm::search)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
endforeach()
list(TRANSFORM fuzz_targets PREPEND fuzz_)
add_custom_target(fuzzers DEPENDS ${fuzz_targets})
