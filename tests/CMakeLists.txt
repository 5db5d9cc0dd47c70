# Tests mirror the code: core/ and io/ are pure (no GL); renderer/ shares one headless
# GL context per binary (support/gl_fixture.hpp). Data paths come from the build.
find_package(GTest REQUIRED)
include(GoogleTest)

set(PANOVIEW_GOLDEN_DIR "${CMAKE_SOURCE_DIR}/golden_images")
set(PANOVIEW_TEST_OUTPUT_DIR "${CMAKE_BINARY_DIR}/test-output")
# The project's shared data (the paper, YARP captures) beside the checkout, when present.
get_filename_component(PANOVIEW_SHARED_DIR "${CMAKE_SOURCE_DIR}/../shared" ABSOLUTE)

add_library(panoview_test_support STATIC support/image_compare.cpp support/test_frames.cpp)
target_include_directories(panoview_test_support PUBLIC support)
target_link_libraries(panoview_test_support PUBLIC panoview::core panoview::io GTest::gtest
  PRIVATE OpenCV::core OpenCV::imgproc OpenCV::imgcodecs)
target_compile_definitions(panoview_test_support PUBLIC
  PANOVIEW_TEST_SHADER_DIR="${PANOVIEW_SHADER_DIR}"
  PANOVIEW_TEST_ASSET_DIR="${PANOVIEW_ASSET_DIR}"
  PANOVIEW_TEST_GOLDEN_DIR="${PANOVIEW_GOLDEN_DIR}"
  PANOVIEW_TEST_OUTPUT_DIR="${PANOVIEW_TEST_OUTPUT_DIR}"
  PANOVIEW_TEST_SHARED_DIR="${PANOVIEW_SHARED_DIR}"
  PANOVIEW_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")

function(panoview_test name)
  cmake_parse_arguments(T "" "LABEL" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE panoview_test_support GTest::gtest_main ${T_LIBS})
  gtest_discover_tests(${name} PROPERTIES LABELS ${T_LABEL} DISCOVERY_TIMEOUT 60)
endfunction()

panoview_test(test_core LABEL pure
  SOURCES core/test_orientation.cpp core/test_orientation_predictor.cpp core/test_camera_model.cpp core/test_hmd_lens.cpp
          core/test_panorama_geometry.cpp core/test_safety_guard.cpp core/test_log_limiter.cpp core/test_depth.cpp
  LIBS panoview::io OpenCV::core OpenCV::calib3d)
# The renderer's CPU algorithms: pure, no GL.
panoview_test(test_renderer_cpu LABEL pure
  SOURCES renderer/cpu/test_lens_grid.cpp renderer/cpu/test_direct_lens_grid.cpp renderer/cpu/test_atlas_coverage.cpp
          renderer/cpu/test_depth_parallax.cpp
  LIBS panoview::renderer_cpu panoview::io)
panoview_test(test_io LABEL pure
  SOURCES io/test_camera_yaml.cpp io/test_frame_index.cpp io/test_hmd_profile.cpp io/test_recording.cpp
          io/test_panorama_export.cpp
  LIBS OpenCV::core)
panoview_test(test_robot LABEL pure
  SOURCES robot/test_head.cpp robot/test_import.cpp robot/test_video_source.cpp robot/test_replay_source.cpp
          robot/test_frame_dump.cpp
  LIBS panoview::robot OpenCV::core)
panoview_test(test_sim LABEL gl
  SOURCES robot/sim/test_sim.cpp robot/sim/test_sim_depth.cpp
  LIBS panoview::sim panoview::renderer panoview::io panoview::eval)
panoview_test(test_operator LABEL gl
  SOURCES operator/test_compositor.cpp operator/test_status_text.cpp operator/test_display_loop.cpp
          operator/test_latency.cpp operator/test_replay.cpp operator/test_view_recorder.cpp operator/test_pose_source.cpp
          operator/test_openhmd_pose.cpp
  LIBS panoview::operator panoview::robot nlohmann_json::nlohmann_json)
panoview_test(test_serve LABEL net
  SOURCES serve/test_robot_server.cpp
  LIBS panoview::serve)
panoview_test(test_eval LABEL pure
  SOURCES eval/test_measures.cpp
  LIBS panoview::eval)
# YARP's protocol against real captures (pure: no sockets here).
panoview_test(test_yarp LABEL pure
  SOURCES yarp/test_yarp_protocol.cpp
  LIBS panoview::yarp)
panoview_test(test_yarp_loopback LABEL net
  SOURCES yarp/test_yarp_loopback.cpp
  LIBS panoview::yarp panoview::robot)
# GCC 12 flags std::variant members of moved yarp::Values as maybe-uninitialized (a false
# positive; yarp/src/protocol.cpp says the same for itself).
target_compile_options(test_yarp_loopback PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
target_compile_options(test_yarp PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
panoview_test(test_net LABEL net
  SOURCES net/test_protocol.cpp net/test_reassembly.cpp net/test_rate_control.cpp net/test_jpeg_clock_link.cpp
          net/test_endpoints.cpp
  LIBS panoview::net)
target_compile_definitions(test_net PRIVATE ASIO_STANDALONE)
panoview_test(test_renderer LABEL gl
  SOURCES renderer/test_gl_layer.cpp renderer/test_splice.cpp renderer/test_stereo.cpp
          renderer/test_shaders.cpp renderer/test_golden.cpp renderer/test_depth.cpp
  LIBS panoview::renderer OpenCV::core OpenCV::imgproc OpenCV::imgcodecs OpenCV::calib3d)
# The GL tests check the binding points both languages read (shaders/include/bindings.inc.glsl).
target_include_directories(test_renderer PRIVATE ${PANOVIEW_SHADER_DIR}/include)
target_include_directories(test_sim PRIVATE ${PANOVIEW_SHADER_DIR}/include)

# A real window under Xvfb (no display needed).
find_program(PANOVIEW_XVFB_RUN xvfb-run)
add_executable(test_window renderer/test_window.cpp)
target_link_libraries(test_window PRIVATE panoview_test_support panoview::renderer GTest::gtest_main)
if(PANOVIEW_XVFB_RUN)
  add_test(NAME window.presents_under_xvfb
    COMMAND ${PANOVIEW_XVFB_RUN} -a -s "-screen 0 1920x1080x24" $<TARGET_FILE:test_window>)
  set_tests_properties(window.presents_under_xvfb PROPERTIES LABELS gl)
else()
  message(WARNING "xvfb-run not found: the window test is not run (scripts/install-deps.sh installs it)")
endif()

# The program itself, as a user runs it: bad input must give a clear error, not a crash.
add_test(NAME cli.render_demo COMMAND panoview render --frames ${PANOVIEW_ASSET_DIR}/demo
  --out ${PANOVIEW_TEST_OUTPUT_DIR}/cli/hmd.png --atlas-size 1024x512)
add_test(NAME cli.missing_frames_dir COMMAND panoview render --frames /nonexistent/frames)
set_tests_properties(cli.missing_frames_dir PROPERTIES WILL_FAIL FALSE
  PASS_REGULAR_EXPRESSION "camera /nonexistent/frames/left.yaml: file does not exist")
add_test(NAME cli.bad_frame_directories
  COMMAND ${CMAKE_COMMAND} -DPANOVIEW=$<TARGET_FILE:panoview> -DASSETS=${PANOVIEW_ASSET_DIR}
          -DOUT=${PANOVIEW_TEST_OUTPUT_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_bad_input.cmake)
add_test(NAME cli.robot_operator_loopback
  COMMAND ${CMAKE_COMMAND} -DPANOVIEW=$<TARGET_FILE:panoview> -DASSETS=${PANOVIEW_ASSET_DIR}
          -DOUT=${PANOVIEW_TEST_OUTPUT_DIR} -DPORT=47811 -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_link.cmake)
set_tests_properties(cli.robot_operator_loopback PROPERTIES LABELS net RESOURCE_LOCK port47811)
add_test(NAME cli.one_camera_silent
  COMMAND ${CMAKE_COMMAND} -DPANOVIEW=$<TARGET_FILE:panoview> -DASSETS=${PANOVIEW_ASSET_DIR}
          -DOUT=${PANOVIEW_TEST_OUTPUT_DIR} -DPORT=47818 -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_one_eye.cmake)
set_tests_properties(cli.one_camera_silent PROPERTIES LABELS "gl;net" RESOURCE_LOCK port47818)
# A run that never connected exits non-zero and says so.
add_test(NAME cli.operator_never_connected COMMAND panoview operator --connect 127.0.0.1:47819 --duration 1)
set_tests_properties(cli.operator_never_connected PROPERTIES LABELS net RESOURCE_LOCK port47819 WILL_FAIL TRUE)
add_test(NAME cli.operator_never_connected_says_so COMMAND panoview operator --connect 127.0.0.1:47819 --duration 1)
set_tests_properties(cli.operator_never_connected_says_so PROPERTIES LABELS net RESOURCE_LOCK port47819
  PASS_REGULAR_EXPRESSION "operator: never connected to 127.0.0.1:47819")
add_test(NAME cli.sim_robot
  COMMAND ${CMAKE_COMMAND} -DPANOVIEW=$<TARGET_FILE:panoview> -DOUT=${PANOVIEW_TEST_OUTPUT_DIR} -DPORT=47812
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_sim.cmake)
set_tests_properties(cli.sim_robot PROPERTIES LABELS "gl;net" RESOURCE_LOCK port47812)
add_test(NAME cli.sim_depth_stereo
  COMMAND ${CMAKE_COMMAND} -DPANOVIEW=$<TARGET_FILE:panoview> -DOUT=${PANOVIEW_TEST_OUTPUT_DIR} -DASSETS=${PANOVIEW_ASSET_DIR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_depth.cmake)
set_tests_properties(cli.sim_depth_stereo PROPERTIES LABELS "gl;net")
add_test(NAME cli.operator_display_loop
  COMMAND ${CMAKE_COMMAND} -DPANOVIEW=$<TARGET_FILE:panoview> -DASSETS=${PANOVIEW_ASSET_DIR}
          -DOUT=${PANOVIEW_TEST_OUTPUT_DIR} -DPORT=47813 -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_display.cmake)
set_tests_properties(cli.operator_display_loop PROPERTIES LABELS "gl;net" RESOURCE_LOCK port47813)
add_test(NAME cli.fec_rebuilds_frames_over_a_lossy_link
  COMMAND ${CMAKE_COMMAND} -DPANOVIEW=$<TARGET_FILE:panoview> -DASSETS=${PANOVIEW_ASSET_DIR}
          -DOUT=${PANOVIEW_TEST_OUTPUT_DIR} -DPORT=47816 -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_fec.cmake)
set_tests_properties(cli.fec_rebuilds_frames_over_a_lossy_link PROPERTIES LABELS net RESOURCE_LOCK port47816)
add_test(NAME cli.rate_control_keeps_a_slow_link_short
  COMMAND ${CMAKE_COMMAND} -DPANOVIEW=$<TARGET_FILE:panoview> -DASSETS=${PANOVIEW_ASSET_DIR}
          -DOUT=${PANOVIEW_TEST_OUTPUT_DIR} -DPORT=47817 -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_rate.cmake)
set_tests_properties(cli.rate_control_keeps_a_slow_link_short PROPERTIES LABELS net RESOURCE_LOCK port47817)
add_test(NAME cli.operator_hmd_from_openhmd
  COMMAND ${CMAKE_COMMAND} -DPANOVIEW=$<TARGET_FILE:panoview> -DASSETS=${PANOVIEW_ASSET_DIR}
          -DOUT=${PANOVIEW_TEST_OUTPUT_DIR} -DPORT=47815 -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_openhmd.cmake)
set_tests_properties(cli.operator_hmd_from_openhmd PROPERTIES LABELS "gl;net" RESOURCE_LOCK port47815)
# RUN_SERIAL: these check that the display loop keeps its rate, which needs the machine.
foreach(mode panoramic direct)
  add_test(NAME cli.sim_all_in_one_${mode}
    COMMAND ${CMAKE_COMMAND} -DPANOVIEW=$<TARGET_FILE:panoview> -DOUT=${PANOVIEW_TEST_OUTPUT_DIR} -DMODE=${mode}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_allinone.cmake)
  set_tests_properties(cli.sim_all_in_one_${mode} PROPERTIES LABELS "gl;net" RUN_SERIAL TRUE)
endforeach()
if(PANOVIEW_XVFB_RUN)
  add_test(NAME cli.sim_window_under_xvfb
    COMMAND ${CMAKE_COMMAND} -DPANOVIEW=$<TARGET_FILE:panoview> -DOUT=${PANOVIEW_TEST_OUTPUT_DIR} -DMODE=panoramic
            -DXVFB_RUN=${PANOVIEW_XVFB_RUN} -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_allinone.cmake)
  set_tests_properties(cli.sim_window_under_xvfb PROPERTIES LABELS "gl;net")
endif()
add_test(NAME cli.record_replay_export_import
  COMMAND ${CMAKE_COMMAND} -DPANOVIEW=$<TARGET_FILE:panoview> -DOUT=${PANOVIEW_TEST_OUTPUT_DIR}
          -DDATA=${CMAKE_CURRENT_SOURCE_DIR}/data -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_record_replay.cmake)
set_tests_properties(cli.record_replay_export_import PROPERTIES LABELS "gl;net")
# A YARP robot whose name server is not there: it keeps trying and says so; having served
# nothing, it exits non-zero and says why.
add_test(NAME cli.yarp_name_server_down
  COMMAND panoview robot --source yarp --yarp-name-server 127.0.0.1:1 --listen 127.0.0.1:47814 --duration 2)
set_tests_properties(cli.yarp_name_server_down PROPERTIES LABELS net RESOURCE_LOCK port47814 WILL_FAIL TRUE)
add_test(NAME cli.yarp_name_server_down_says_so
  COMMAND panoview robot --source yarp --yarp-name-server 127.0.0.1:1 --listen 127.0.0.1:47815 --duration 2)
set_tests_properties(cli.yarp_name_server_down_says_so PROPERTIES LABELS net RESOURCE_LOCK port47815
  PASS_REGULAR_EXPRESSION "yarp name server 127.0.0.1:1: .*retrying in.*robot: no operator connected and the source gave no frame in 2 s")
# panoview's robot side against a real YARP world: YARP's own name server, fake cameras and
# fake head (../shared/peers, built by scripts/peers.sh). Without one each test says it was
# skipped and how to supply it (tests/interop/yarp_interop.sh). One world at a time.
foreach(case frames reach first_contact watchdog restarts read_only torso icub_check)
  add_test(NAME interop.yarp4.${case}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/interop/yarp_interop.sh $<TARGET_FILE:panoview> ${PANOVIEW_TEST_OUTPUT_DIR} ${case})
  set_tests_properties(interop.yarp4.${case} PROPERTIES LABELS "interop;net" SKIP_RETURN_CODE 77 RESOURCE_LOCK yarp_world
    TIMEOUT 240)
endforeach()
# The same against YARP 3.x, where one is installed (PANOVIEW_YARP3_PREFIX).
foreach(case frames reach first_contact)
  add_test(NAME interop.yarp3.${case}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/interop/yarp_interop.sh $<TARGET_FILE:panoview> ${PANOVIEW_TEST_OUTPUT_DIR} ${case}
            --wire 3)
  set_tests_properties(interop.yarp3.${case} PROPERTIES LABELS "interop;net" SKIP_RETURN_CODE 77 RESOURCE_LOCK yarp_world
    TIMEOUT 240)
endforeach()
add_test(NAME cli.eval_panoramic_beats_direct
  COMMAND ${CMAKE_COMMAND} -DPANOVIEW=$<TARGET_FILE:panoview> -DOUT=${PANOVIEW_TEST_OUTPUT_DIR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_eval.cmake)
set_tests_properties(cli.eval_panoramic_beats_direct PROPERTIES LABELS "gl;net" TIMEOUT 300)
add_test(NAME docs.splice_eval_report
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${PANOVIEW_TEST_OUTPUT_DIR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_splice_report.cmake)
add_test(NAME cli.predict_not_a_time COMMAND panoview sim --predict soon --duration 1)
set_tests_properties(cli.predict_not_a_time PROPERTIES PASS_REGULAR_EXPRESSION "--predict: prediction: expected auto, off or milliseconds from 0 to 200, got 'soon'")
add_test(NAME cli.stereo_path_unknown COMMAND panoview render --frames ${PANOVIEW_ASSET_DIR}/demo --stereo-path mesh)
set_tests_properties(cli.stereo_path_unknown PROPERTIES PASS_REGULAR_EXPRESSION "--stereo-path: stereo path: unknown path 'mesh' \\(expected auto, grid or per-pixel\\)")
add_test(NAME cli.stereo_path_auto COMMAND panoview info)
set_tests_properties(cli.stereo_path_auto PROPERTIES PASS_REGULAR_EXPRESSION "stereo pass \\(--stereo-path auto\\): (grid|per-pixel)")
add_test(NAME cli.gl_info COMMAND panoview info)
set_tests_properties(cli.gl_info PROPERTIES PASS_REGULAR_EXPRESSION "GL driver .*renderer: ")
# Every folder's includes against the dependency graph in docs/architecture.md (GL, EGL,
# GLFW and shaderc only in renderer/gl) ...
add_test(NAME layering.includes_follow_the_graph
  COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_SOURCE_DIR} -DGRAPH=${CMAKE_SOURCE_DIR}/docs/architecture.md
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_layering.cmake)
# ... and the check fails on a tree that breaks it, naming each broken include.
add_test(NAME layering.check_catches_a_broken_graph
  COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_CURRENT_SOURCE_DIR}/data/layering -DGRAPH=${CMAKE_SOURCE_DIR}/docs/architecture.md
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_layering.cmake)
set_tests_properties(layering.check_catches_a_broken_graph PROPERTIES PASS_REGULAR_EXPRESSION
  "core/src/uses_net.cpp: includes panoview/net/endpoints.hpp, which core/ may not include \\(net\\).*net/src/opens_a_window.cpp: includes <GLFW/glfw3.h>, which only renderer/gl/ may include.*robot/src/draws.cpp: includes panoview/renderer/panorama_renderer.hpp, which robot/ may not include \\(renderer\\)")

# The compositor's benchmarks stay small enough to bundle for a GPU machine.
if(PANOVIEW_BUILD_BENCH)
  add_test(NAME layering.bench_needs_no_heavy_libraries
    COMMAND ${CMAKE_COMMAND} -DREADELF=${CMAKE_READELF}
      "-DBINARIES=$<TARGET_FILE:panoview_bench>;$<TARGET_FILE:panoview_bench_net>;$<TARGET_FILE:panoview_bench_memory>"
      -P ${CMAKE_CURRENT_SOURCE_DIR}/check_bench_libs.cmake)
  # ... and the bundle made of them runs with nothing from this machine but the GL driver.
  add_test(NAME bench.gpu_bundle_stands_on_its_own
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_gpu_bundle.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}
      ${PANOVIEW_TEST_OUTPUT_DIR}/gpu_bundle)
  set_tests_properties(bench.gpu_bundle_stands_on_its_own PROPERTIES LABELS gl)
endif()

# The packet decoder under libFuzzer (clang from Debian), bounded in time, on the committed
# seed corpus (regenerate it with: build/tests/panoview_make_fuzz_corpus tests/fuzz/corpus).
add_executable(panoview_make_fuzz_corpus fuzz/make_corpus.cpp)
target_link_libraries(panoview_make_fuzz_corpus PRIVATE panoview::net)
# The same for the YARP protocol (regenerate: build/tests/panoview_make_yarp_fuzz_corpus tests/fuzz/yarp_corpus).
add_executable(panoview_make_yarp_fuzz_corpus fuzz/make_yarp_corpus.cpp)
target_link_libraries(panoview_make_yarp_fuzz_corpus PRIVATE panoview::yarp)
find_program(PANOVIEW_CLANGXX NAMES clang++ clang++-14)
set(PANOVIEW_FUZZ_SECONDS 20 CACHE STRING "Seconds the test suite fuzzes each decoder")
if(PANOVIEW_CLANGXX)
  set(_fuzz_bin "${CMAKE_CURRENT_BINARY_DIR}/fuzz/packet_decoder_fuzzer")
  file(MAKE_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}/fuzz")
  set(_fuzz_src ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz_packet_decoder.cpp
                ${CMAKE_SOURCE_DIR}/net/src/protocol.cpp ${CMAKE_SOURCE_DIR}/net/src/reassembly.cpp
                ${CMAKE_SOURCE_DIR}/net/src/fec.cpp
                ${CMAKE_SOURCE_DIR}/core/src/camera_model.cpp ${CMAKE_SOURCE_DIR}/core/src/orientation.cpp)
  get_target_property(_eigen_inc Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
  add_custom_command(OUTPUT "${_fuzz_bin}"
    COMMAND "${PANOVIEW_CLANGXX}" -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined
            -fno-sanitize-recover=undefined
            -I${CMAKE_SOURCE_DIR}/core/include -I${CMAKE_SOURCE_DIR}/net/include -I${_eigen_inc}
            -DUSE_SSSE3 -mssse3 ${_fuzz_src} -lcm256cc -o "${_fuzz_bin}"
    DEPENDS ${_fuzz_src}
    COMMENT "Building the packet-decoder fuzzer with clang/libFuzzer")
  # YARP's protocol: stand-alone, so only its own source.
  set(_yarp_fuzz_bin "${CMAKE_CURRENT_BINARY_DIR}/fuzz/yarp_protocol_fuzzer")
  set(_yarp_fuzz_src ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz_yarp_protocol.cpp ${CMAKE_SOURCE_DIR}/yarp/src/protocol.cpp)
  add_custom_command(OUTPUT "${_yarp_fuzz_bin}"
    COMMAND "${PANOVIEW_CLANGXX}" -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined
            -fno-sanitize-recover=undefined -I${CMAKE_SOURCE_DIR}/yarp/include
            ${_yarp_fuzz_src} -o "${_yarp_fuzz_bin}"
    DEPENDS ${_yarp_fuzz_src}
    COMMENT "Building the YARP protocol fuzzer with clang/libFuzzer")
  add_custom_target(panoview_fuzzers ALL DEPENDS "${_fuzz_bin}" "${_yarp_fuzz_bin}")
  add_test(NAME fuzz.packet_decoder
    COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=1
            sh -c "rm -rf \"$1\" && mkdir -p \"$1\" && exec \"$0\" -max_total_time=${PANOVIEW_FUZZ_SECONDS} -rss_limit_mb=2048 -print_final_stats=1 \"$1\" \"$2\""
            "${_fuzz_bin}" "${PANOVIEW_TEST_OUTPUT_DIR}/fuzz-corpus" "${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus")
  set_tests_properties(fuzz.packet_decoder PROPERTIES LABELS fuzz TIMEOUT 300)
  add_test(NAME fuzz.yarp_protocol
    COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=1
            sh -c "rm -rf \"$1\" && mkdir -p \"$1\" && exec \"$0\" -max_total_time=${PANOVIEW_FUZZ_SECONDS} -rss_limit_mb=2048 -print_final_stats=1 \"$1\" \"$2\""
            "${_yarp_fuzz_bin}" "${PANOVIEW_TEST_OUTPUT_DIR}/yarp-fuzz-corpus" "${CMAKE_CURRENT_SOURCE_DIR}/fuzz/yarp_corpus")
  set_tests_properties(fuzz.yarp_protocol PROPERTIES LABELS fuzz TIMEOUT 300)
else()
  message(WARNING "clang++ not found: the fuzz tests are not built (scripts/install-deps.sh installs it)")
endif()

# OpenXR: the pure view and layer maths, and the session against Monado (the real runtime
# from ../shared/peers, scripts/peers.sh) with the Khronos validation layer.
panoview_test(test_xr LABEL pure SOURCES xr/test_xr_views.cpp LIBS panoview::xr)
set(PANOVIEW_MONADO_GLX_PREFIX "/opt/panoview-peers/monado-glx" CACHE PATH
  "Monado built with GLX (scripts/peers.sh): the OpenXR window-binding test's runtime")
add_executable(test_openxr_monado xr/test_openxr_monado.cpp)
target_link_libraries(test_openxr_monado PRIVATE panoview_test_support GTest::gtest_main panoview::operator panoview::xr)
foreach(case ProjectionLayersShowTheHeadlessRenderersPicture EquirectLayersHoldTheAtlasAndCopyOnlyWhatChanged
             BadLayerValuesNeverReachTheRuntime RecentringTurnsTheAppSpaceToTheHeadsHeading)
  add_test(NAME interop.openxr.${case}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/xr/with_monado.sh ${PANOVIEW_TEST_OUTPUT_DIR}/openxr_env
            $<TARGET_FILE:test_openxr_monado> --gtest_filter=OpenXr.${case})
  # Any error Monado logs (its validation of every call) fails the test.
  # One Monado at a time: the runtime's state folder is one per machine.
  set_tests_properties(interop.openxr.${case} PROPERTIES LABELS "interop;gl" SKIP_RETURN_CODE 77 TIMEOUT 120
    RESOURCE_LOCK openxr_runtime
    FAIL_REGULAR_EXPRESSION "ERROR \\[;VALID_ERROR;XR_ERROR_[A-Z_]+: xr")
endforeach()
add_test(NAME interop.openxr.cli_sim_both_layer_modes
  COMMAND ${CMAKE_COMMAND} -DPANOVIEW=$<TARGET_FILE:panoview> -DOUT=${PANOVIEW_TEST_OUTPUT_DIR} -DSRC=${PROJECT_SOURCE_DIR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_openxr.cmake)
set_tests_properties(interop.openxr.cli_sim_both_layer_modes PROPERTIES LABELS "interop;gl;net" TIMEOUT 300
  RESOURCE_LOCK openxr_runtime
  SKIP_REGULAR_EXPRESSION "SKIPPED: no Monado")
if(PANOVIEW_XVFB_RUN)
  # The desktop (GLX) binding under Xvfb: handed over, and refused by name by a Monado
  # built without GLX.
  add_test(NAME interop.openxr.window_binding_handed_over
    COMMAND ${PANOVIEW_XVFB_RUN} -a -s "-screen 0 1280x720x24" bash ${CMAKE_CURRENT_SOURCE_DIR}/xr/with_monado.sh
            ${PANOVIEW_TEST_OUTPUT_DIR}/openxr_env $<TARGET_FILE:test_openxr_monado>
            --gtest_filter=OpenXrDesktop.TheWindowBindingIsHandedOverAndARefusalNamed)
  set_tests_properties(interop.openxr.window_binding_handed_over PROPERTIES LABELS "interop;gl" SKIP_RETURN_CODE 77
    TIMEOUT 120 RESOURCE_LOCK openxr_runtime)
  # And taken, by the Monado variant built with GLX (scripts/peers.sh).
  add_test(NAME interop.openxr.window_binding_submits_frames
    COMMAND ${CMAKE_COMMAND} -E env PANOVIEW_MONADO_PREFIX=${PANOVIEW_MONADO_GLX_PREFIX}
            ${PANOVIEW_XVFB_RUN} -a -s "-screen 0 1280x720x24" bash ${CMAKE_CURRENT_SOURCE_DIR}/xr/with_monado.sh
            ${PANOVIEW_TEST_OUTPUT_DIR}/openxr_env $<TARGET_FILE:test_openxr_monado>
            --gtest_filter=OpenXrDesktop.AWindowSessionSubmitsProjectionFrames)
  set_tests_properties(interop.openxr.window_binding_submits_frames PROPERTIES LABELS "interop;gl" SKIP_RETURN_CODE 77
    TIMEOUT 120 RESOURCE_LOCK openxr_runtime FAIL_REGULAR_EXPRESSION "ERROR \\[;VALID_ERROR;XR_ERROR_[A-Z_]+: xr")
endif()
add_test(NAME openxr.missing_runtime_is_named COMMAND test_openxr_monado --gtest_filter=OpenXrWithoutRuntime.*)
set_tests_properties(openxr.missing_runtime_is_named PROPERTIES LABELS "gl")
# A session the runtime loses (a test API layer between panoview and Monado queues
# LOSS_PENDING and fails the frame calls with XR_ERROR_SESSION_LOST after some frames).
find_package(OpenXR REQUIRED CONFIG)
add_library(panoview_xr_lose_session MODULE xr/lose_session_layer/lose_session_layer.cpp)
target_link_libraries(panoview_xr_lose_session PRIVATE OpenXR::headers)
set_target_properties(panoview_xr_lose_session PROPERTIES CXX_VISIBILITY_PRESET hidden)
file(GENERATE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/xr_layers/XrApiLayer_panoview_lose_session.json CONTENT
"{\"file_format_version\": \"1.0.0\", \"api_layer\": {\"name\": \"XR_APILAYER_PANOVIEW_lose_session\",
 \"library_path\": \"$<TARGET_FILE:panoview_xr_lose_session>\", \"api_version\": \"1.0\",
 \"implementation_version\": \"1\", \"description\": \"panoview's tests: loses the session after some frames\"}}
")
add_test(NAME interop.openxr.cli_lost_session_is_survived
  COMMAND ${CMAKE_COMMAND} -DPANOVIEW=$<TARGET_FILE:panoview> -DOUT=${PANOVIEW_TEST_OUTPUT_DIR} -DSRC=${PROJECT_SOURCE_DIR}
          -DLAYERS=${CMAKE_CURRENT_BINARY_DIR}/xr_layers -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_openxr_lost.cmake)
set_tests_properties(interop.openxr.cli_lost_session_is_survived PROPERTIES LABELS "interop;gl;net" TIMEOUT 300
  RESOURCE_LOCK openxr_runtime
  SKIP_REGULAR_EXPRESSION "SKIPPED: no Monado")
add_dependencies(test_openxr_monado panoview_xr_lose_session)
