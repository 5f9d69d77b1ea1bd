# libFuzzer targets, built with clang++ directly (the project's compiler is gcc and cannot be
# switched per target): every fuzz/fuzz_<name>.cpp is compiled with
# -fsanitize=fuzzer,address,undefined together with the core sources it needs, built by the
# `tests` target and run by ctest for a bounded time over fuzz/corpus/<name>.
find_program(VEGNAV_CLANGXX NAMES clang++ clang++-14)
if(NOT VEGNAV_CLANGXX)
  message(STATUS "vegetation_nav: clang++ not found, fuzz targets skipped")
  return()
endif()
set(VEGNAV_FUZZ_TIME 30 CACHE STRING "[s] ctest run time per fuzz target")

# name -> core sources it links (relative to src/core).
set(VEGNAV_FUZZ_model_loader
    learning/svm.cpp learning/svm_train.cpp learning/svm_model_io.cpp learning/platt.cpp
    learning/feature_scaling.cpp io/training_set.cpp io/key_value_file.cpp io/atomic_file.cpp
    remission/remission_classifier.cpp remission/remission_lut.cpp)

# <libsvm/svm.h>: add its parent only when it is not a default system directory (-isystem
# /usr/include breaks libstdc++'s #include_next).
get_filename_component(vegnav_svm_parent ${LIBSVM_INCLUDE_DIR} DIRECTORY)
set(vegnav_fuzz_inc -I${PROJECT_SOURCE_DIR}/include -isystem ${EIGEN3_INCLUDE_DIR})
if(NOT vegnav_svm_parent STREQUAL "/usr/include")
  list(APPEND vegnav_fuzz_inc -isystem ${vegnav_svm_parent})
endif()

foreach(name model_loader)
  set(bin ${CMAKE_CURRENT_BINARY_DIR}/fuzz_${name})
  set(srcs ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${name}.cpp)
  foreach(s ${VEGNAV_FUZZ_${name}})
    list(APPEND srcs ${PROJECT_SOURCE_DIR}/src/core/${s})
  endforeach()
  file(GLOB_RECURSE hdrs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/include/vegetation_nav/core/*.hpp)
  add_custom_command(OUTPUT ${bin}
    COMMAND ${VEGNAV_CLANGXX} -std=c++17 -g -O1 -fno-omit-frame-pointer
            -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
            -Wall -Wextra -Werror
            ${vegnav_fuzz_inc}
            ${srcs} ${LIBSVM_LIBRARY} -pthread -o ${bin}
    DEPENDS ${srcs} ${hdrs}
    COMMENT "clang++ libFuzzer target fuzz_${name}"
    VERBATIM)
  add_custom_target(fuzz_${name} DEPENDS ${bin})
  if(TARGET tests)
    add_dependencies(tests fuzz_${name})
  endif()
  # libFuzzer adds new inputs to the first corpus directory: a scratch one in the build tree,
  # so the checked-in seeds stay untouched; crash artifacts land in the build tree too.
  add_test(NAME fuzz_${name}
    COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=1
            ${bin} -max_total_time=${VEGNAV_FUZZ_TIME} -timeout=10 -rss_limit_mb=2048
            -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/crash_${name}_
            ${CMAKE_CURRENT_BINARY_DIR}/corpus_${name} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/corpus_${name})
endforeach()
