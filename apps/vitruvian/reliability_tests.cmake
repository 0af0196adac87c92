# Reliability (docs/reliability.md): numbers checked, outputs that cannot
# hurt, interruptions. Included from CMakeLists.txt inside VITRUVIAN_BUILD_TESTS,
# after the fixtures (corpus, scenes, wave) and vitruvian_expect_error.
set(rel ${CMAKE_CURRENT_BINARY_DIR}/cli-test-out/reliability)
file(MAKE_DIRECTORY ${rel})

# Numbers: NaN, inf and negative seeds on the command line, one clear line.
vitruvian_expect_error(cli.number_nan_height "--height.*finite number" model --height nan)
vitruvian_expect_error(cli.number_nan_scale "--scale.*finite number"
  motion import ${PROJECT_SOURCE_DIR}/tests/data/wave.bvh --scale nan --out ${rel}/wave.jsonl)
vitruvian_expect_error(cli.number_inf_place "--place.*finite number"
  motion import ${PROJECT_SOURCE_DIR}/tests/data/wave.bvh --place 0 inf 2000 --out ${rel}/wave.jsonl)
vitruvian_expect_error(cli.number_nan_fps "--fps.*finite number"
  localize --cloud ${rel} --fps nan --out ${rel}/loc)
vitruvian_expect_error(cli.number_negative_seed "--seed.*must be >= 0"
  synth corpus --only A --max-frames 1 --seed -1 --out ${rel}/corpus)
vitruvian_expect_error(cli.camera_index_too_large "camera index 99999999999 is out of range"
  track 99999999999 --init-pose ${CMAKE_CURRENT_BINARY_DIR}/cli-test-out/pose14.jsonl)
vitruvian_expect_error(cli.likelihood_same_dof_twice "--dofs.*two different"
  likelihood ${PROJECT_SOURCE_DIR}/tests/data/one-frame/000000.png --dofs elbow_right elbow_right)
# Configs: inf (was a segfault), an integer a double cannot hold, no bound on particles, typos.
file(WRITE ${rel}/inf.toml "[cluster]\nheight_scale = inf\n")
vitruvian_expect_error(cli.localize_config_inf "inf.toml.*cluster.height_scale' must be a finite number"
  localize --cloud ${rel} --config ${rel}/inf.toml --out ${rel}/loc)
file(WRITE ${rel}/huge.toml "[cluster]\nheight_scale = 1e300\n")
vitruvian_expect_error(cli.localize_config_huge "huge.toml.*cluster.height_scale' is out of range"
  localize --cloud ${rel} --config ${rel}/huge.toml --out ${rel}/loc)
file(WRITE ${rel}/particles.toml "[tracker]\nparticles = 100000000\n")
vitruvian_expect_error(cli.localize_config_particles_bound "particles.toml.*tracker.particles.*out of range"
  localize --cloud ${rel} --config ${rel}/particles.toml --out ${rel}/loc)
file(WRITE ${rel}/track-particles.toml "[filter]\nparticles = 100000000\n")
vitruvian_expect_error(cli.track_config_particles_bound "track-particles.toml.*filter.particles.*100000"
  config --config ${rel}/track-particles.toml)
file(WRITE ${rel}/big-integer.toml "[filter]\nbandwidth_scale = 9007199254740993\n")
vitruvian_expect_error(cli.config_integer_for_a_float "big-integer.toml.*filter.bandwidth_scale"
  config --config ${rel}/big-integer.toml)
vitruvian_expect_error(cli.config_unknown_key_nearest "did you mean 'filter.particles'"
  config --config ${CMAKE_CURRENT_BINARY_DIR}/cli-test-out/typo.toml)
file(WRITE ${rel}/zone-typo.toml "[[safety.zone]]\nname = \"cell\"\nlevel = \"stop\"\ncirkle = [0, 0, 1]\n")
vitruvian_expect_error(cli.localize_zone_unknown_key_nearest "did you mean 'safety.zone\\[0\\].circle'"
  localize --cloud ${rel} --config ${rel}/zone-typo.toml --out ${rel}/loc)
# Calibrations: NaN focal lengths, dt: u saturating to 255.
file(WRITE ${rel}/tof-nan.yml "%YAML:1.0\nimage_width: 176\nimage_height: 144\nfocal: .Nan\ncx: 87.5\ncy: 71.5\n")
vitruvian_expect_error(cli.calibration_nan_focal "tof-nan.yml.*'focal' is -?nan"
  localize --depth ${PROJECT_SOURCE_DIR}/tests/data/one-frame --camera ${rel}/tof-nan.yml --out ${rel}/loc)
file(WRITE ${rel}/cam-u8.yml "%YAML:1.0\nimage_width: 640\nimage_height: 480\ncamera_matrix: !!opencv-matrix\n  rows: 3\n  cols: 3\n  dt: u\n  data: [700, 0, 320, 0, 700, 240, 0, 0, 1]\n")
vitruvian_expect_error(cli.calibration_integer_matrix "cam-u8.yml.*camera_matrix' must be stored as floating point"
  track ${PROJECT_SOURCE_DIR}/tests/data/one-frame --camera ${rel}/cam-u8.yml --init-pose ${CMAKE_CURRENT_BINARY_DIR}/cli-test-out/pose14.jsonl --out ${rel}/track)
# Ground truth: an empty file is no score of MOTA 0.
file(WRITE ${rel}/empty-gt.jsonl "")
vitruvian_expect_error(cli.localize_empty_truth "empty-gt.jsonl.*holds no frames"
  localize --depth ${CMAKE_CURRENT_BINARY_DIR}/cli-test-out/scenes/crossing/depth
  --camera ${CMAKE_CURRENT_BINARY_DIR}/cli-test-out/scenes/crossing/tof.yml --gt ${rel}/empty-gt.jsonl
  --no-video --no-progress --out ${rel}/loc)
set_tests_properties(cli.localize_empty_truth PROPERTIES FIXTURES_REQUIRED scenes)

# Outputs that cannot hurt.
file(WRITE ${rel}/model-in.toml "")
add_test(NAME cli.output_setup_model COMMAND vitruvian model --out ${rel}/model-in.toml)
set_tests_properties(cli.output_setup_model PROPERTIES FIXTURES_SETUP model_in)
vitruvian_expect_error(cli.output_equal_to_input "model-in.toml.*input of this run"
  model --from ${rel}/model-in.toml --out ${rel}/model-in.toml)
set_tests_properties(cli.output_equal_to_input PROPERTIES FIXTURES_REQUIRED model_in)
file(MAKE_DIRECTORY ${rel}/elsewhere)
file(WRITE ${rel}/elsewhere/keep.toml "keep")
file(CREATE_LINK ${rel}/elsewhere/keep.toml ${rel}/link-out.toml SYMBOLIC)
vitruvian_expect_error(cli.output_symlink_out_of_its_folder "link-out.toml.*symlink out of its folder"
  model --out ${rel}/link-out.toml)
vitruvian_expect_error(cli.output_folder_is_a_file "--out.*is a file, not a folder"
  track ${PROJECT_SOURCE_DIR}/tests/data/one-frame --init-pose ${CMAKE_CURRENT_BINARY_DIR}/cli-test-out/pose14.jsonl
  --no-progress --out ${rel}/elsewhere/keep.toml)
vitruvian_expect_error(cli.disparity_png_out "--out.*names the PFM"
  disparity ${PROJECT_SOURCE_DIR}/tests/data/one-frame/000000.png ${PROJECT_SOURCE_DIR}/tests/data/one-frame/000000.png
  --out ${rel}/d.png)
vitruvian_expect_error(cli.evaluate_plot_without_image_extension "wave_error.xyz.*image extension"
  evaluate --gt ${CMAKE_CURRENT_BINARY_DIR}/cli-test-out/wave_gt.jsonl --poses ${CMAKE_CURRENT_BINARY_DIR}/cli-test-out/wave.jsonl
  --plot ${rel}/wave_error.xyz)
set_tests_properties(cli.evaluate_plot_without_image_extension PROPERTIES FIXTURES_REQUIRED wave)
# A device is never replaced (as root, `model --out /dev/full` used to replace /dev/full):
# a FIFO made for the test stands in for it.
add_test(NAME cli.output_fifo_setup COMMAND mkfifo ${rel}/fifo.toml)
set_tests_properties(cli.output_fifo_setup PROPERTIES FIXTURES_SETUP fifo)
add_test(NAME cli.output_fifo_cleanup COMMAND ${CMAKE_COMMAND} -E rm -f ${rel}/fifo.toml)
set_tests_properties(cli.output_fifo_cleanup PROPERTIES FIXTURES_CLEANUP fifo)
vitruvian_expect_error(cli.output_fifo_refused "fifo.toml.*device, FIFO or socket"
  model --out ${rel}/fifo.toml)
set_tests_properties(cli.output_fifo_refused PROPERTIES FIXTURES_REQUIRED fifo TIMEOUT 20)

# Interruptions: SIGINT, SIGTERM and SIGKILL in the middle of a run.
set(cli_out ${CMAKE_CURRENT_BINARY_DIR}/cli-test-out)
foreach(sig INT TERM KILL)
  add_test(NAME cli.track_interrupted_${sig}
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/interrupt_test.py $<TARGET_FILE:vitruvian>
                   ${rel} track ${sig} LOOP:${cli_out}/corpus/A/frames --init-gt ${cli_out}/corpus/A/gt.jsonl
                   --particles 100)
  set_tests_properties(cli.track_interrupted_${sig} PROPERTIES FIXTURES_REQUIRED corpus TIMEOUT 300)
  add_test(NAME cli.localize_interrupted_${sig}
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/interrupt_test.py $<TARGET_FILE:vitruvian>
                   ${rel} localize ${sig} --depth LOOP:${cli_out}/scenes/crossing/depth
                   --camera ${cli_out}/scenes/crossing/tof.yml --config ${cli_out}/scenes/crossing/localize.toml)
  set_tests_properties(cli.localize_interrupted_${sig} PROPERTIES FIXTURES_REQUIRED scenes TIMEOUT 300)
endforeach()
# A live input that stops delivering (a camera unplugged): a FIFO whose writer goes.
add_test(NAME cli.track_live_input_disappears
         COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/live_input_test.py $<TARGET_FILE:vitruvian>
                 ${rel} ${cli_out}/corpus/A/frames ${cli_out}/corpus/A/gt.jsonl)
set_tests_properties(cli.track_live_input_disappears PROPERTIES FIXTURES_REQUIRED corpus TIMEOUT 600)
# A video damaged in the middle and a frame size that changes: one line, the frames done kept.
add_test(NAME cli.reliability_corpus30
         COMMAND vitruvian synth corpus --only A --max-frames 30 --no-progress --out ${rel}/corpus30)
add_test(NAME cli.reliability_bad_inputs
         COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/make_bad_inputs.py ${rel}/corpus30/A/A.mp4
                 ${rel}/corpus30/A/frames/000000.png ${rel}/bad)
set_tests_properties(cli.reliability_corpus30 PROPERTIES FIXTURES_SETUP corpus30)
set_tests_properties(cli.reliability_bad_inputs PROPERTIES FIXTURES_REQUIRED corpus30 FIXTURES_SETUP bad_inputs)
vitruvian_expect_error(cli.track_damaged_video "damaged.mp4 ended after [0-9]+ of the 30 frames its header announces"
  track ${rel}/bad/damaged.mp4 --init-gt ${rel}/corpus30/A/gt.jsonl --particles 50 --no-video --no-progress
  --out ${rel}/damaged)
vitruvian_expect_error(cli.track_frame_size_changes "resized.*frame 1 is 1x1, the first was 640x480"
  track ${rel}/bad/resized --init-gt ${rel}/corpus30/A/gt.jsonl --particles 50 --no-progress --out ${rel}/resized)
set_tests_properties(cli.track_damaged_video cli.track_frame_size_changes PROPERTIES FIXTURES_REQUIRED "corpus30;bad_inputs")
file(MAKE_DIRECTORY ${rel}/depth1)
add_test(NAME cli.reliability_depth1
         COMMAND ${CMAKE_COMMAND} -E copy ${cli_out}/scenes/crossing/depth/000000.png ${rel}/depth1/000000.png)
set_tests_properties(cli.reliability_depth1 PROPERTIES FIXTURES_REQUIRED scenes FIXTURES_SETUP depth1)
vitruvian_expect_error(cli.localize_depth_size_against_camera "000000.png.*is 176x144, the camera.*is 640x480"
  localize --depth ${rel}/depth1 --camera ${rel}/corpus30/A/camera.yml --no-progress --out ${rel}/loc)
set_tests_properties(cli.localize_depth_size_against_camera PROPERTIES FIXTURES_REQUIRED "corpus30;depth1")
