# Calibration of the virtual rig end to end, in two modes.
#   cmake -DMODE=record -DGRAB=tricam-grab -DSCENE=checkerboard.yaml -DFRAMES=18 -DDIR=rec -P virtual_rig.cmake
#     renders the calibration scene into a fresh recording DIR (an old one is removed first).
#   cmake -DMODE=calibrate -DCALIBRATE=tricam-calibrate -DCOMPARE=tricam-calib-rig-compare -DDIR=rec
#         -DTRUTH=tricam.yaml -DOUT=estimate.yaml "-DARGS=--board;8x6;--square;0.06" -P virtual_rig.cmake
#     calibrates from the recording, writes OUT and compares it with TRUTH (focal lengths 0.5 %, principal
#     points 1 px, poses 2 mm and 0.2°); fails when the calibration fails or any error is out of tolerance.
if(MODE STREQUAL "record")
  file(REMOVE_RECURSE "${DIR}")
  execute_process(COMMAND "${GRAB}" --device "${SCENE}" --frames ${FRAMES} --record "${DIR}" --no-pcd
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  message("${out}${err}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "tricam-grab failed (exit ${rc})")
  endif()
  if(NOT EXISTS "${DIR}/index.csv")
    message(FATAL_ERROR "tricam-grab wrote no recording to ${DIR}")
  endif()
elseif(MODE STREQUAL "calibrate")
  file(REMOVE "${OUT}")
  execute_process(COMMAND "${CALIBRATE}" ${ARGS} --recording "${DIR}" --out "${OUT}" --json
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  message("${err}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "tricam-calibrate failed (exit ${rc})")
  endif()
  execute_process(COMMAND "${COMPARE}" "${TRUTH}" "${OUT}" RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  message("${out}${err}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "the calibration is out of tolerance (exit ${rc})")
  endif()
else()
  message(FATAL_ERROR "virtual_rig.cmake: MODE must be record or calibrate")
endif()
