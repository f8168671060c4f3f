# ctest script for sdk/example.cpp (the standalone .fbrdf reader's example, format versions 1-4):
# compile it with the C++ compiler given (CXX) and exactly `-std=c++17 -I sdk`, from the source
# tree (SRC), into OUT; run it on the version 3 f16 fixture and check its output (the file's
# version and bands, twelve finite non-negative values of fr, a sample with a positive pdf equal
# to pdf(wi, wo)); then on a corrupt copy, which must fail naming the file.
file(MAKE_DIRECTORY ${OUT})
execute_process(COMMAND ${CXX} -std=c++17 -I sdk sdk/example.cpp -o ${OUT}/fbrdf_example
                WORKING_DIRECTORY ${SRC} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "compiling sdk/example.cpp with ${CXX} -std=c++17 -I sdk failed (${rc}):\n${out}${err}")
endif()

set(fixture ${SRC}/tests/compress/data/v3_f16_bases.fbrdf)
execute_process(COMMAND ${OUT}/fbrdf_example ${fixture} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message(STATUS "example output:\n${out}${err}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "fbrdf_example failed on ${fixture} (${rc})")
endif()
if(NOT out MATCHES "version 3, 5 spectral bands \\(400-600 nm\\), 1 lobe\\(s\\), one-sided, f16")
  message(FATAL_ERROR "fbrdf_example: wrong file description")
endif()
if(out MATCHES "nan|inf")
  message(FATAL_ERROR "fbrdf_example printed a NaN or an infinity")
endif()
# Four values of fr per row, each a non-negative number (no sign), some of them positive.
string(REGEX MATCHALL "nm: [0-9][0-9.e+-]* [0-9][0-9.e+-]* [0-9][0-9.e+-]* [0-9][0-9.e+-]*\n" rows "${out}")
if(NOT "${rows}" MATCHES "[1-9]")
  message(FATAL_ERROR "fbrdf_example: every fr printed is 0")
endif()
list(LENGTH rows n)
if(NOT n EQUAL 3)
  message(FATAL_ERROR "fbrdf_example: expected 3 rows of 4 values of fr, got ${n}")
endif()
if(NOT out MATCHES "pdf ([0-9.e+-]+), pdf\\(wi, wo\\) ([0-9.e+-]+)")
  message(FATAL_ERROR "fbrdf_example: no sample line")
endif()
set(p1 ${CMAKE_MATCH_1})
set(p2 ${CMAKE_MATCH_2})
if(NOT p1 GREATER 0 OR NOT p1 STREQUAL p2)
  message(FATAL_ERROR "fbrdf_example: the sample's pdf ${p1} must be > 0 and equal pdf(wi, wo) ${p2}")
endif()

# A flipped byte in the payload (20 bytes before the end: a D basis coefficient), and the file
# cut short: each fails, naming the file (POSIX cp, dd, head and printf make the copies).
set(bad ${OUT}/flipped.fbrdf)
set(cut ${OUT}/truncated.fbrdf)
file(SIZE ${fixture} size)
math(EXPR at "${size} - 20")
math(EXPR keep "${size} / 2")
execute_process(COMMAND sh -c "cp '${fixture}' '${bad}' && chmod u+w '${bad}' && printf '\\377' | dd of='${bad}' bs=1 seek=${at} conv=notrunc 2>/dev/null && head -c ${keep} '${fixture}' > '${cut}'"
                RESULT_VARIABLE rc)
file(SIZE ${bad} bad_size)
if(NOT rc EQUAL 0 OR NOT bad_size EQUAL size)
  message(FATAL_ERROR "could not write the corrupt copies (${rc})")
endif()
execute_process(COMMAND ${OUT}/fbrdf_example ${bad} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc EQUAL 0 OR NOT err MATCHES "flipped.fbrdf: checksum mismatch")
  message(FATAL_ERROR "fbrdf_example on a flipped byte: expected a failure naming the file, got (${rc}) ${out}${err}")
endif()
execute_process(COMMAND ${OUT}/fbrdf_example ${cut} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc EQUAL 0 OR NOT err MATCHES "truncated.fbrdf: .*(truncated|header implies)")
  message(FATAL_ERROR "fbrdf_example on a truncated file: expected a failure naming the file, got (${rc}) ${out}${err}")
endif()
