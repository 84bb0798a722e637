# libFuzzer targets, built in the sanitizer build with clang (scripts/setup.sh --sanitize
# turns VANTAGE_BUILD_FUZZERS on there; scripts/fuzz.sh builds and runs them). They link that
# build's libraries, whose readers core/CMakeLists.txt instruments for libFuzzer's coverage,
# so the fuzz phase compiles six files instead of the readers' thirty again.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang" OR NOT VANTAGE_SANITIZE)
  message(FATAL_ERROR "VANTAGE_BUILD_FUZZERS needs the sanitizer build with clang: configure "
                      "with CXX=clang++ -DVANTAGE_SANITIZE=ON (see scripts/fuzz.sh)")
endif()

# The site loader once more, with FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION: it lets site
# inputs with a wrong template sha256 through to the PNG decoder, which a fuzzer could
# otherwise never reach. fuzz_site_loader's calls bind to this copy (linked before the
# libraries); the libraries' own calls keep theirs (-Bsymbolic-functions).
add_library(vantage_fuzz_site_file STATIC ${PROJECT_SOURCE_DIR}/core/site/site_file.cpp)
target_compile_definitions(vantage_fuzz_site_file PRIVATE FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION
                           VANTAGE_VERSION="${PROJECT_VERSION}")
target_compile_options(vantage_fuzz_site_file PRIVATE -O1 -fsanitize=fuzzer-no-link)
target_link_libraries(vantage_fuzz_site_file PUBLIC vantage_runtime PRIVATE vantage_warnings)

# One fuzzer per reader: fuzz_<name> from fuzz_<name>.cpp; scripts/fuzz.sh runs each on its
# seed corpus tests/fuzz/corpus/<name>/.
foreach(name site_loader json_reader project_reader gltf_loader recording_reader)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  if(name STREQUAL "site_loader")
    target_link_libraries(fuzz_${name} PRIVATE vantage_fuzz_site_file)
  endif()
  target_link_libraries(fuzz_${name} PRIVATE vantage_core vantage_warnings)
endforeach()
