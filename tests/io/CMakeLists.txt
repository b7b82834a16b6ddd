# ParaView reads what the writers write (label: io). One test, two steps, run by a cmake -P
# driver: write_sample_frames writes a 3D and a 2D series with both writers, then pvpython runs
# check_paraview.py on each .pvd/.xmf pair. Without pvpython the test FAILS (CI installs
# python3-paraview); it never passes silently.
add_executable(unisph_write_sample_frames write_sample_frames.cpp)
target_link_libraries(unisph_write_sample_frames PRIVATE unisph_io)
unisph_target_defaults(unisph_write_sample_frames)  # the house flags (-fno-math-errno, SIMD level, warnings)

find_program(PVPYTHON pvpython DOC "ParaView's pvpython for the io test (python3-paraview)")

add_test(NAME io.paraview_reads_frames
         COMMAND ${CMAKE_COMMAND}
                 -DWRITER=$<TARGET_FILE:unisph_write_sample_frames>
                 -DPVPYTHON=${PVPYTHON}
                 -DCHECK=${CMAKE_CURRENT_SOURCE_DIR}/check_paraview.py
                 -DOUT=${CMAKE_CURRENT_BINARY_DIR}/paraview_frames
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/run_paraview_check.cmake)
set_tests_properties(io.paraview_reads_frames PROPERTIES LABELS io TIMEOUT 300)
