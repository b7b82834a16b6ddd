# Driver of the io test: cmake -DWRITER=<write_sample_frames> -DPVPYTHON=<pvpython>
#   -DCHECK=<check_paraview.py> -DOUT=<absolute output dir> -P run_paraview_check.cmake
foreach(var WRITER CHECK OUT)
  if(NOT ${var})
    message(FATAL_ERROR "run_paraview_check.cmake: -D${var}=... is required")
  endif()
endforeach()
if(NOT PVPYTHON OR PVPYTHON MATCHES "NOTFOUND$" OR NOT EXISTS "${PVPYTHON}")
  message(FATAL_ERROR "pvpython not found (PVPYTHON='${PVPYTHON}'): install python3-paraview "
                      "or configure with -DPVPYTHON=/path/to/pvpython. This test does not pass "
                      "without ParaView.")
endif()
if(NOT IS_ABSOLUTE "${OUT}")
  message(FATAL_ERROR "OUT must be absolute (ParaView's XDMF readers crash on relative paths)")
endif()

file(REMOVE_RECURSE "${OUT}")
execute_process(COMMAND "${WRITER}" "${OUT}" RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "write_sample_frames failed (${rc})")
endif()

foreach(series sample3d sample2d)
  execute_process(COMMAND "${PVPYTHON}" "${CHECK}" "${OUT}/${series}.pvd" "${OUT}/${series}.xmf"
                          1000 velocity,density,pressure,id
                  RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "ParaView check of ${OUT}/${series}.{pvd,xmf} failed (${rc})")
  endif()
endforeach()
