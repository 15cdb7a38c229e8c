# Recognition module: unit tests, a reduced experiment and the CLI's bad-input handling.
add_executable(tricam-test-recognition test_recognition.cpp)
target_link_libraries(tricam-test-recognition PRIVATE tricam_recognition tricam_sim tricam_cloud tricam_core
                      GTest::gtest GTest::gtest_main)
target_compile_definitions(tricam-test-recognition PRIVATE TRICAM_DATA_DIR="${TRICAM_DATA_DIR}")
gtest_discover_tests(tricam-test-recognition DISCOVERY_MODE PRE_TEST PROPERTIES TIMEOUT ${TRICAM_TIMEOUT_120})

set(_rec $<TARGET_FILE:tricam-recognition>)
# The one-number summary names its design; the rows split the label condition by bar colour and add the grey bar.
add_test(NAME cli.recognition.json
         COMMAND ${_rec} --json --pairs 1 --learn 8 --test 4)
set_tests_properties(cli.recognition.json PROPERTIES TIMEOUT ${TRICAM_TIMEOUT_120} PASS_REGULAR_EXPRESSION
  "\"min_yaw_gap_deg\":[0-9.e-]+,\"hide\":\"left\",\"summary\":\\{\"condition\":\"label\",\"design\":\"[^\"]+\",\"test_frames\":8,\"cases\":\\{\"no_detection\":\\{\"accuracy\":[0-9.e-]+,.*\"detection\":\\{\"accuracy\":[0-9.e-]+,.*\"compensation\":\\{\"accuracy\":[0-9.e-]+,.*\"rows\":\\[\\{\"row\":\"own_colour\",[^{]*\"frames\":4,.*\"row\":\"partner_colour\",[^{]*\"frames\":4,.*\"row\":\"label_summary\",.*\"row\":\"grey\",[^{]*\"frames\":8,")
# The table printed without --json: the rows and the minimum yaw gap it used.
add_test(NAME cli.recognition.table
         COMMAND ${_rec} --pairs 1 --learn 8 --test 4 --occluder grey,label)
set_tests_properties(cli.recognition.table PROPERTIES TIMEOUT ${TRICAM_TIMEOUT_120} PASS_REGULAR_EXPRESSION
  "minimum yaw gap between a test view and any learning view: [0-9.]+ deg.*grey bar +\\| +8 \\|.*own label colour +\\| +4 \\|.*partner's label colour +\\| +4 \\|")
add_test(NAME cli.recognition.bad_occluder COMMAND sh -c "${_rec} --occluder wood 2>&1; echo rc=$?")
set_tests_properties(cli.recognition.bad_occluder PROPERTIES PASS_REGULAR_EXPRESSION "--occluder: expected label, grey or household, got 'wood'.*rc=2")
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
# --hide mixed: left, right, both in turn, one row per placement (2 objects × 6 frames: 4 frames each).
add_test(NAME cli.recognition.hide_mixed
         COMMAND ${_rec} --json --pairs 1 --learn 8 --test 6 --occluder grey --hide mixed)
set_tests_properties(cli.recognition.hide_mixed PROPERTIES TIMEOUT ${TRICAM_TIMEOUT_120} PASS_REGULAR_EXPRESSION
  "\"hide\":\"mixed\".*\"row\":\"left.grey\",[^{]*\"hide\":\"left\",\"frames\":4,.*\"row\":\"right.grey\",[^{]*\"hide\":\"right\",\"frames\":4,.*\"row\":\"both.grey\",[^{]*\"hide\":\"both\",\"frames\":4,")
add_test(NAME cli.recognition.bad_hide COMMAND sh -c "${_rec} --hide up 2>&1; echo rc=$?")
set_tests_properties(cli.recognition.bad_hide PROPERTIES PASS_REGULAR_EXPRESSION "--hide: expected left, right, both or mixed, got 'up'.*rc=2")
# Household occluders, left / right / both in turn (2 objects × 6 frames: 4 per placement).
add_test(NAME cli.recognition.household
         COMMAND ${_rec} --json --pairs 1 --learn 8 --test 6 --occluder household --hide mixed)
set_tests_properties(cli.recognition.household PROPERTIES TIMEOUT ${TRICAM_TIMEOUT_120} PASS_REGULAR_EXPRESSION
  "\"summary\":\\{\"condition\":\"household\",.*\"row\":\"left.household\",[^{]*\"frames\":4,.*\"row\":\"right.household\",[^{]*\"frames\":4,.*\"row\":\"both.household\",[^{]*\"frames\":4,")
