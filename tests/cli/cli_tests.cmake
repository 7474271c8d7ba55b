# Tests of the wvs program: exit codes, one-line errors on stderr, nothing on stdout on failure.
set(WVS_EXAMPLE ${PROJECT_SOURCE_DIR}/examples/step-ibvs.json)

add_test(NAME cli_step_answers_the_shipped_example COMMAND wvs step --input ${WVS_EXAMPLE})
set_tests_properties(cli_step_answers_the_shipped_example PROPERTIES LABELS cli
                     PASS_REGULAR_EXPRESSION "\"velocity\"")

add_test(NAME cli_step_reads_stdin
         COMMAND sh -c "$<TARGET_FILE:wvs> step < ${WVS_EXAMPLE}")
set_tests_properties(cli_step_reads_stdin PROPERTIES LABELS cli PASS_REGULAR_EXPRESSION "\"diagnostics\"")

# Bad input: non-zero exit, a line naming the field on stderr and an empty stdout.
function(wvs_cli_bad_input name json field)
  add_test(NAME cli_step_rejects_${name}
           COMMAND sh -c "out=$(printf '%s' '${json}' | $<TARGET_FILE:wvs> step 2>err-${name}.txt); rc=$?; \
test $rc -ne 0 && test -z \"$out\" && test $(wc -l < err-${name}.txt) -eq 1 && grep -F '${field}' err-${name}.txt")
  set_tests_properties(cli_step_rejects_${name} PROPERTIES LABELS cli)
endfunction()
wvs_cli_bad_input(malformed_json "{\"method\": " "input")
wvs_cli_bad_input(missing_camera "{\"method\": \"ibvs\", \"lambda\": 0.5, \"points\": []}" "camera")
wvs_cli_bad_input(unknown_method "{\"method\": \"pbvs\"}" "method")

add_test(NAME cli_step_rejects_a_negative_depth
         COMMAND sh -c "sed 's/\"Z\": 0.8/\"Z\": -0.8/' ${WVS_EXAMPLE} > bad-z.json && grep -q -- '-0.8' bad-z.json && \
! $<TARGET_FILE:wvs> step --input bad-z.json > out-bad-z.txt 2> err-bad-z.txt && test ! -s out-bad-z.txt && grep -F '.Z' err-bad-z.txt")
set_tests_properties(cli_step_rejects_a_negative_depth PROPERTIES LABELS cli)

add_test(NAME cli_step_rejects_a_missing_file COMMAND wvs step --input /nonexistent/request.json)
set_tests_properties(cli_step_rejects_a_missing_file PROPERTIES LABELS cli WILL_FAIL TRUE)

file(GLOB WVS_CLI_TEST_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_LIST_DIR}/*_cli_tests.cmake)
foreach(file ${WVS_CLI_TEST_FILES})
  include(${file})
endforeach()

# lambda has no default: a request without it is refused, naming it.
add_test(NAME cli_step_rejects_a_request_without_lambda
         COMMAND sh -c "grep -v '\"lambda\"' ${WVS_EXAMPLE} > no-lambda.json && ! grep -q lambda no-lambda.json && \
! $<TARGET_FILE:wvs> step --input no-lambda.json > out-no-lambda.txt 2> err-no-lambda.txt && test ! -s out-no-lambda.txt && \
test $(wc -l < err-no-lambda.txt) -eq 1 && grep -F 'lambda' err-no-lambda.txt")
set_tests_properties(cli_step_rejects_a_request_without_lambda PROPERTIES LABELS cli)
