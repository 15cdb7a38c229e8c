# Runs one tool on a table of cases and checks what it prints on stderr and the exit status.
#   cmake -DTOOL=tricam-grab -DEXE=path -DCASES=grab.cases -DWORK=dir -DDATA=dir -DSELECT=errors|outputs
#         -P run_cases.cmake
#
# The table has one case per line, "EXIT | CHECK | ARGUMENTS" (blank lines and lines starting with # are skipped):
#   EXIT 2  bad usage (unknown option, missing option, malformed value). stderr must be exactly
#           "TOOL: MESSAGE\n" followed by the tool's usage text (what --help prints on stdout), nothing else.
#   EXIT 1  bad input (a missing or unreadable file, a bad YAML, PCD, image or recording). stderr must be exactly
#           one line, "TOOL: MESSAGE\n".
#   In both, MESSAGE must match the regex CHECK (which names the offending file or option) and stderr must hold
#   no text meant for programmers: no C++ signature, source path or line, PCL or OpenCV location, OpenCV log
#   line, libpng / libjpeg message, or std::terminate text.
#   EXIT 0  an output case: the run must succeed, and CHECK lists paths (relative to WORK, separated by spaces)
#           that must exist after it; the first directory of each is removed before it runs.
# SELECT=errors runs the cases with EXIT 1 and 2, SELECT=outputs those with EXIT 0.
#
# The tools run in WORK, which this script makes afresh with the bad inputs below, so that the cases name the
# files by relative paths. In ARGUMENTS, @DATA@ is the data directory. Every failure is reported; the script
# fails at the end if any case failed.

cmake_minimum_required(VERSION 3.21)  # file(COPY_FILE); "@DATA@" is literal text (CMP0053)

foreach(v TOOL EXE CASES WORK DATA SELECT)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "run_cases.cmake: -D${v}=... is required")
  endif()
endforeach()

# ---- the inputs the cases use, made in WORK
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}/not_a_recording")
file(WRITE "${WORK}/not_a_recording/readme.txt" "a directory without index.csv\n")
file(WRITE "${WORK}/garbage.yaml" "tof: [unclosed\n  : : :\n")
file(WRITE "${WORK}/empty.yaml" "")
file(WRITE "${WORK}/rig_no_height.yaml" "tof:\n  width: 176\n")
file(WRITE "${WORK}/scene_no_rig.yaml" "name: broken\nframes: 1\n")
file(WRITE "${WORK}/garbage.pcd" "hello world\n")
set(pcd_header "VERSION 0.7\nFIELDS x y z rgba\nSIZE 4 4 4 4\nTYPE F F F U\nCOUNT 1 1 1 1\nWIDTH 100\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 100\n")
file(WRITE "${WORK}/truncated.pcd" "${pcd_header}DATA binary\nabcdefgh")
file(WRITE "${WORK}/xyz_only.pcd" "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n0 0 1\n0.1 0 1\n")
# A valid organized 2x2 cloud with colour (the grid view needs no X server).
file(WRITE "${WORK}/grid.pcd" "VERSION 0.7\nFIELDS x y z rgba\nSIZE 4 4 4 4\nTYPE F F F U\nCOUNT 1 1 1 1\nWIDTH 2\nHEIGHT 2\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 4\nDATA ascii\n0 0 1 4294901760\n0.1 0 1 4278255360\n0 0.1 1 4278190335\n0.1 0.1 1 4294967295\n")
file(WRITE "${WORK}/not_an_image.png" "this is text, not a PNG\n")
file(WRITE "${WORK}/not_an_image.jpg" "this is text, not a JPEG\n")
# A PNG cut short: libpng prints its own error while decoding it.
execute_process(COMMAND head -c 2000 "${DATA}/middlebury/tsukuba/disparity_left.png"
                OUTPUT_FILE "${WORK}/truncated.png" RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cannot make truncated.png")
endif()
# A Middlebury folder whose disparity image is damaged, and one without images.
file(MAKE_DIRECTORY "${WORK}/middlebury_damaged")
file(COPY "${DATA}/middlebury/tsukuba/" DESTINATION "${WORK}/middlebury_damaged")
file(COPY_FILE "${WORK}/truncated.png" "${WORK}/middlebury_damaged/disparity_left.png")
# A recording whose index is damaged.
file(MAKE_DIRECTORY "${WORK}/damaged_recording")
file(WRITE "${WORK}/damaged_recording/index.csv" "not a tricam index\n")
file(COPY_FILE "${DATA}/rigs/tricam.yaml" "${WORK}/damaged_recording/rig.yaml")
file(WRITE "${WORK}/a_file" "a file where a directory is expected\n")
# An output directory where the first fused PCD cannot be written (a directory has its name).
file(MAKE_DIRECTORY "${WORK}/blocked_out/000000_fused.pcd")
file(WRITE "${WORK}/database.txt" "not a recognition database\n")
# A recognition database that loads: one view of one object (CVFH: 308 shape values, 68 colour values).
string(REPEAT " 0" 376 zeros)
file(WRITE "${WORK}/valid_database.txt" "tricam-recognition-db 1\ndescriptor cvfh\nshape_scale 1\ncolour_scale 1\n"
           "colour_weight 0.5\nlabels 1\nbox\nviews 1 308 68\n0${zeros}\n")

# ---- the usage text, for the usage errors
execute_process(COMMAND "${EXE}" --help WORKING_DIRECTORY "${WORK}" RESULT_VARIABLE rc OUTPUT_VARIABLE usage
                ERROR_VARIABLE err TIMEOUT 30)
if(NOT rc EQUAL 0 OR usage STREQUAL "" OR NOT err STREQUAL "")
  message(FATAL_ERROR "${TOOL} --help: exit ${rc}, stdout '${usage}', stderr '${err}'")
endif()

# Text meant for programmers, never for the user.
set(forbidden
  "::[A-Za-z_]+\\("                   # a C++ function signature
  "\\.(cpp|cc|h|hpp)(:[0-9]+|[^A-Za-z0-9_]|$)"  # a source file
  "/build/"                           # a build path (OpenCV's and PCL's sources)
  " @ [0-9]+"                         # PCL's "@ line"
  "terminate called"
  "what\\(\\)"
  "Assertion failed"
  "\\[pcl::"                          # PCL's console
  "OpenCV\\([0-9]"                    # cv::Exception's what()
  "\\[ *(ERROR|WARN|INFO):"           # OpenCV's log
  "libpng|libjpeg|Premature end"      # the image decoders' own messages
  "__PRETTY_FUNCTION__"
  "virtual [^ ]+ [A-Za-z_:]+\\(")      # a virtual member's signature

file(STRINGS "${CASES}" lines)
set(failures 0)
set(ran 0)
foreach(line IN LISTS lines)
  if(line MATCHES "^[ \t]*(#|$)")
    continue()
  endif()
  if(NOT line MATCHES "^ *([012]) *\\| *([^|]*[^ |]) *\\| *(.*)$")
    message(FATAL_ERROR "${CASES}: bad line '${line}'")
  endif()
  set(expect "${CMAKE_MATCH_1}")
  set(check "${CMAKE_MATCH_2}")
  string(REPLACE "@DATA@" "${DATA}" argstr "${CMAKE_MATCH_3}")
  if((SELECT STREQUAL "outputs") AND NOT expect EQUAL 0)
    continue()
  elseif((SELECT STREQUAL "errors") AND expect EQUAL 0)
    continue()
  endif()
  separate_arguments(args UNIX_COMMAND "${argstr}")
  math(EXPR ran "${ran} + 1")
  set(problem "")
  if(expect EQUAL 0)
    separate_arguments(outputs UNIX_COMMAND "${check}")
    foreach(output IN LISTS outputs)
      string(REGEX REPLACE "/.*" "" top "${output}")
      file(REMOVE_RECURSE "${WORK}/${top}")
    endforeach()
  endif()
  execute_process(COMMAND "${EXE}" ${args} WORKING_DIRECTORY "${WORK}" RESULT_VARIABLE rc OUTPUT_VARIABLE out
                  ERROR_VARIABLE err TIMEOUT 60)
  if(NOT rc STREQUAL "${expect}")
    string(APPEND problem "\n    exit status ${rc}, expected ${expect}")
  endif()
  if(expect EQUAL 0)
    foreach(output IN LISTS outputs)
      if(NOT EXISTS "${WORK}/${output}")
        string(APPEND problem "\n    ${output} was not created")
      endif()
    endforeach()
  else()
    if(NOT err MATCHES "^${TOOL}: ([^\n]+)\n")
      string(APPEND problem "\n    stderr does not start with one line '${TOOL}: MESSAGE'")
    else()
      set(message_line "${CMAKE_MATCH_1}")
      string(LENGTH "${TOOL}: ${message_line}\n" head_length)
      string(SUBSTRING "${err}" ${head_length} -1 rest)
      if(NOT message_line MATCHES "${check}")
        string(APPEND problem "\n    the message does not match '${check}'")
      endif()
      if(expect EQUAL 2 AND NOT rest STREQUAL usage)
        string(APPEND problem "\n    after the message, stderr is not the usage text")
      elseif(expect EQUAL 1 AND NOT rest STREQUAL "")
        string(APPEND problem "\n    stderr has more than the one line")
      endif()
    endif()
    foreach(re IN LISTS forbidden)
      if(err MATCHES "${re}")
        string(APPEND problem "\n    stderr matches '${re}' ('${CMAKE_MATCH_0}')")
      endif()
    endforeach()
  endif()
  if(problem)
    math(EXPR failures "${failures} + 1")
    message("FAIL ${TOOL} ${argstr}${problem}\n    stderr: ${err}")
  else()
    string(REGEX REPLACE "\n.*" "" first "${err}")
    message("ok   ${TOOL} ${argstr}  ->  ${rc}  ${first}")
  endif()
endforeach()
if(ran EQUAL 0)
  message(FATAL_ERROR "${CASES}: no case for SELECT=${SELECT}")
endif()
if(failures GREATER 0)
  message(FATAL_ERROR "${failures} of ${ran} cases failed")
endif()
message("all ${ran} cases passed")
