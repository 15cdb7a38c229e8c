# Recognition module: unit tests, a reduced experiment and the CLI's bad-input handling.
add_executable(tricam-test-recognition test_recognition.cpp)
target_link_libraries(tricam-test-recognition PRIVATE tricam_recognition tricam_sim tricam_cloud tricam_core
                      GTest::gtest GTest::gtest_main)
target_compile_definitions(tricam-test-recognition PRIVATE TRICAM_DATA_DIR="${TRICAM_DATA_DIR}")
gtest_discover_tests(tricam-test-recognition DISCOVERY_MODE PRE_TEST PROPERTIES TIMEOUT 120)

set(_rec $<TARGET_FILE:tricam-recognition>)
add_test(NAME cli.recognition.json
         COMMAND ${_rec} --json --pairs 1 --learn 8 --test 4)
set_tests_properties(cli.recognition.json PROPERTIES TIMEOUT 120 PASS_REGULAR_EXPRESSION
  "\"cases\":\\{\"no_detection\":\\{\"accuracy\":[0-9.e-]+,.*\"detection\":\\{\"accuracy\":[0-9.e-]+,.*\"compensation\":\\{\"accuracy\":[0-9.e-]+,")
add_test(NAME cli.recognition.bad_learn COMMAND sh -c "${_rec} --learn 0 2>&1; echo rc=$?")
set_tests_properties(cli.recognition.bad_learn PROPERTIES PASS_REGULAR_EXPRESSION "--learn must be at least 2.*rc=2")
add_test(NAME cli.recognition.bad_option COMMAND sh -c "${_rec} --frobnicate 2>&1; echo rc=$?")
set_tests_properties(cli.recognition.bad_option PROPERTIES PASS_REGULAR_EXPRESSION "unknown option --frobnicate.*rc=2")
add_test(NAME cli.recognition.bad_descriptor COMMAND sh -c "${_rec} --descriptor foo 2>&1; echo rc=$?")
set_tests_properties(cli.recognition.bad_descriptor PROPERTIES PASS_REGULAR_EXPRESSION "expected one of vfh, cvfh, ourcvfh, esf.*rc=2")
add_test(NAME cli.recognition.missing_objects COMMAND sh -c "${_rec} --objects /nonexistent/objects.yaml 2>&1; echo rc=$?")
set_tests_properties(cli.recognition.missing_objects PROPERTIES PASS_REGULAR_EXPRESSION "/nonexistent/objects.yaml.*rc=1")
add_test(NAME cli.recognition.missing_db
         COMMAND sh -c "${_rec} --db /nonexistent/db.txt --classify /nonexistent/cloud.pcd 2>&1; echo rc=$?")
set_tests_properties(cli.recognition.missing_db PROPERTIES PASS_REGULAR_EXPRESSION "/nonexistent/db.txt: cannot open the database.*rc=1")
add_test(NAME cli.recognition.empty_db
         COMMAND sh -c "f=$(mktemp) && ${_rec} --db $f --classify x.pcd 2>&1; echo rc=$?; rm -f $f")
set_tests_properties(cli.recognition.empty_db PROPERTIES PASS_REGULAR_EXPRESSION "empty file, not a tricam recognition database.*rc=1")
