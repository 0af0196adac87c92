add_executable(vitruvian main.cpp bench_command.cpp bench_track_command.cpp bench_localize_command.cpp bench_real_command.cpp config_command.cpp evaluate_command.cpp model_command.cpp motion_command.cpp synth_command.cpp track_command.cpp likelihood_command.cpp localize_command.cpp progress.cpp results.cpp)
target_compile_definitions(vitruvian PRIVATE VITRUVIAN_PRESET_DIR="${PROJECT_SOURCE_DIR}/presets")
target_link_libraries(vitruvian PRIVATE vitruvian::evaluation vitruvian::body vitruvian::synth vitruvian::pose vitruvian::localize vitruvian::io CLI11::CLI11)
if(VITRUVIAN_BUILD_TESTS)
  # Bad input: one clear error line naming the file or option, a non-zero exit, no crash.
  function(vitruvian_expect_error name pattern)
    add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} "-DCMD=$<TARGET_FILE:vitruvian>;${ARGN}"
             "-DPATTERN=${pattern}" -P ${PROJECT_SOURCE_DIR}/tests/expect_error.cmake)
  endfunction()
  # The command line's contract: help, JSON output, one-line errors.
  add_test(NAME cli.help COMMAND vitruvian bench optim --help)
  add_test(NAME cli.bad_option COMMAND vitruvian bench optim --threads -3)
  set_tests_properties(cli.bad_option PROPERTIES WILL_FAIL TRUE)
  add_test(NAME cli.model_prints_toml COMMAND vitruvian model --height 1600)
  set_tests_properties(cli.model_prints_toml PROPERTIES PASS_REGULAR_EXPRESSION "height_mm = 1600")
  add_test(NAME cli.evaluate_missing_file COMMAND vitruvian evaluate --gt /nonexistent.jsonl --poses /nonexistent.jsonl)
  set_tests_properties(cli.evaluate_missing_file PROPERTIES WILL_FAIL TRUE)
  # End to end: retarget a BVH take, write its ground truth, evaluate the poses
  # against it (they are the truth, so every error is zero).
  set(cli_out ${CMAKE_CURRENT_BINARY_DIR}/cli-test-out)
  add_test(NAME cli.motion_import
           COMMAND vitruvian motion import ${PROJECT_SOURCE_DIR}/tests/data/wave.bvh
                   --out ${cli_out}/wave.jsonl --gt ${cli_out}/wave_gt.jsonl)
  set_tests_properties(cli.motion_import PROPERTIES FIXTURES_SETUP wave)
  add_test(NAME cli.evaluate_truth_against_itself
           COMMAND vitruvian evaluate --json --gt ${cli_out}/wave_gt.jsonl --poses ${cli_out}/wave.jsonl
                   --plot ${cli_out}/wave_error.png)
  set_tests_properties(cli.evaluate_truth_against_itself PROPERTIES FIXTURES_REQUIRED wave
                       PASS_REGULAR_EXPRESSION "\"mu_seq_mm\":0\\.0,")
  add_test(NAME cli.motion_export COMMAND vitruvian motion export ${cli_out}/wave.jsonl --out ${cli_out}/wave_back.bvh)
  set_tests_properties(cli.motion_export PROPERTIES FIXTURES_REQUIRED wave)
  add_test(NAME cli.synth_corpus_short
           COMMAND vitruvian synth corpus --only A,B --max-frames 3 --no-progress --out ${cli_out}/corpus)
  set_tests_properties(cli.synth_corpus_short PROPERTIES PASS_REGULAR_EXPRESSION "corpus.json" FIXTURES_SETUP corpus)
  add_test(NAME cli.track_rendered_frames
           COMMAND vitruvian track ${cli_out}/corpus/A/frames --init-gt ${cli_out}/corpus/A/gt.jsonl
                   --particles 60 --no-progress --out ${cli_out}/track)
  set_tests_properties(cli.track_rendered_frames PROPERTIES FIXTURES_REQUIRED corpus PASS_REGULAR_EXPRESSION "Tracked 3 frames")
  add_test(NAME cli.track_keypoints_bvh_realtime
           COMMAND vitruvian track ${cli_out}/corpus/A/frames --init-keypoints ${PROJECT_SOURCE_DIR}/tests/data/keypoints_A_frame0.json
                   --camera ${cli_out}/corpus/A/camera.yml --preset realtime --no-progress
                   --bvh ${cli_out}/track-kp/poses.bvh --out ${cli_out}/track-kp)
  set_tests_properties(cli.track_keypoints_bvh_realtime PROPERTIES FIXTURES_REQUIRED corpus
                       PASS_REGULAR_EXPRESSION "fitted to 7 keypoints.*poses.bvh")
  vitruvian_expect_error(cli.track_too_few_keypoints "keypoints.*need both shoulders"
    track ${cli_out}/corpus/A/frames --init-keypoints ${cli_out}/kp-few.json --no-progress --out ${cli_out}/track-kp-few)
  set_tests_properties(cli.track_too_few_keypoints PROPERTIES FIXTURES_REQUIRED corpus)
  add_test(NAME cli.likelihood_surfaces
           COMMAND vitruvian likelihood ${cli_out}/corpus/A/frames/000002.png --gt ${cli_out}/corpus/A/gt.jsonl
                   --gt-frame 2 --steps 9 --out ${cli_out}/likelihood)
  set_tests_properties(cli.likelihood_surfaces PROPERTIES FIXTURES_REQUIRED corpus PASS_REGULAR_EXPRESSION "fused.png")
  file(WRITE ${cli_out}/not-a-video.mp4 "this is not a video")
  file(WRITE ${cli_out}/pose13.jsonl "{\"frame\": 0, \"state\": [0,0,0,0,0,2600,0,0,0,0,0,0,0]}\n")
  file(WRITE ${cli_out}/pose14.jsonl "{\"frame\": 0, \"state\": [0,0,0,0,150,2600,0,0,0.12,-0.25,0,0,-0.12,-0.25]}\n")
  file(WRITE ${cli_out}/bad-range.toml "[filter]\nparticles = 1\n")
  file(WRITE ${cli_out}/typo.toml "[filter]\nparticle = 100\n")
  file(WRITE ${cli_out}/kp-few.json "{\"points\": {\"nose\": [320, 100]}}\n")
  # A device where a file belongs is refused, not read forever (issue 19).
  vitruvian_expect_error(cli.model_from_device "/dev/zero.*is not a regular file" model --from /dev/zero)
  vitruvian_expect_error(cli.config_from_device "/dev/urandom.*is not a regular file"
    config --config /dev/urandom)
  set_tests_properties(cli.model_from_device cli.config_from_device PROPERTIES TIMEOUT 30)
  vitruvian_expect_error(cli.track_unreadable_video "not-a-video.mp4"
    track ${cli_out}/not-a-video.mp4 --init-pose ${cli_out}/pose14.jsonl)
  # Real-footage inputs: the automatic start's cascades, reference keypoints.
  vitruvian_expect_error(cli.track_missing_cascades "haarcascade_frontalface_alt2.xml.*opencv-data"
    track ${cli_out}/corpus/A/frames --cascades ${cli_out}/no-cascades --no-progress --out ${cli_out}/track-nocasc)
  set_tests_properties(cli.track_missing_cascades PROPERTIES FIXTURES_REQUIRED corpus)
  file(WRITE ${cli_out}/ref-body25.jsonl "{\"type\": \"keypoints\", \"format\": \"body-25\"}\n")
  vitruvian_expect_error(cli.evaluate_keypoints_reference_too_short "kp-seq.jsonl.*ends at frame 1.*frame 2"
    evaluate --keypoints ${cli_out}/kp-seq.jsonl --poses ${cli_out}/track-auto/poses.jsonl)
  set_tests_properties(cli.evaluate_keypoints_reference_too_short PROPERTIES FIXTURES_REQUIRED "corpus;autotrack")
  vitruvian_expect_error(cli.evaluate_keypoints_not_coco "ref-body25.jsonl.*coco-17"
    evaluate --keypoints ${cli_out}/ref-body25.jsonl --poses ${cli_out}/pose14.jsonl)
  vitruvian_expect_error(cli.track_keypoints_frame_missing "kp-seq.jsonl.*no frame 2"
    track ${cli_out}/corpus/A/frames --init-keypoints ${cli_out}/kp-seq.jsonl --start-frame 2 --no-progress --out ${cli_out}/track-kp-seq)
  file(WRITE ${cli_out}/kp-seq.jsonl "{\"frame\": 0, \"keypoints\": null}\n{\"frame\": 1, \"keypoints\": null}\n")
  set_tests_properties(cli.track_keypoints_frame_missing PROPERTIES FIXTURES_REQUIRED corpus)
  add_test(NAME cli.track_automatic_start
           COMMAND vitruvian track ${cli_out}/corpus/A/frames --camera ${cli_out}/corpus/A/camera.yml
                   --particles 60 --no-progress --out ${cli_out}/track-auto)
  set_tests_properties(cli.track_automatic_start PROPERTIES FIXTURES_REQUIRED corpus FIXTURES_SETUP autotrack
                       PASS_REGULAR_EXPRESSION "Tracked 3 frames.*(tracking|searching)")
  vitruvian_expect_error(cli.track_camera_does_not_open "camera 57"
    track 57 --init-pose ${cli_out}/pose14.jsonl)
  vitruvian_expect_error(cli.track_pose_of_wrong_dimension "pose13.jsonl.*13 values, expected 14"
    track ${cli_out}/not-a-video.mp4 --init-pose ${cli_out}/pose13.jsonl)
  vitruvian_expect_error(cli.track_config_out_of_range "bad-range.toml.*filter.particles.*>= 2"
    track ${cli_out}/not-a-video.mp4 --init-pose ${cli_out}/pose13.jsonl --config ${cli_out}/bad-range.toml)
  vitruvian_expect_error(cli.track_show_without_display "--show.*no display"
    track ${cli_out}/not-a-video.mp4 --init-pose ${cli_out}/pose14.jsonl --show)
  set_tests_properties(cli.track_show_without_display PROPERTIES ENVIRONMENT "DISPLAY=;WAYLAND_DISPLAY=")
  vitruvian_expect_error(cli.track_out_not_creatable "option '--out': cannot create folder"
    track ${cli_out}/corpus/A/frames --init-gt ${cli_out}/corpus/A/gt.jsonl --no-progress
    --out /proc/vitruvian-cannot-be-here)
  set_tests_properties(cli.track_out_not_creatable PROPERTIES FIXTURES_REQUIRED corpus)
  vitruvian_expect_error(cli.config_unknown_key "typo.toml.*unknown key 'filter.particle'"
    config --config ${cli_out}/typo.toml)
  vitruvian_expect_error(cli.config_unknown_preset "no preset 'fastest'" config --preset fastest)
  add_test(NAME cli.config_presets_load COMMAND vitruvian config --preset thesis-accuracy)
  set_tests_properties(cli.config_presets_load PROPERTIES PASS_REGULAR_EXPRESSION "particles = 1000")
  # Chapter 4: rendered scenes, localization from stereo and depth, bad inputs.
  add_test(NAME cli.synth_scenes_short
           COMMAND vitruvian synth scenes --only industry1,crossing --max-frames 5 --no-progress --out ${cli_out}/scenes)
  set_tests_properties(cli.synth_scenes_short PROPERTIES PASS_REGULAR_EXPRESSION "scenes.json" FIXTURES_SETUP scenes)
  add_test(NAME cli.localize_depth_scored
           COMMAND vitruvian localize --depth ${cli_out}/scenes/crossing/depth --amplitude ${cli_out}/scenes/crossing/amplitude
                   --camera ${cli_out}/scenes/crossing/tof.yml --config ${cli_out}/scenes/crossing/localize.toml
                   --gt ${cli_out}/scenes/crossing/gt.jsonl --no-progress --out ${cli_out}/localize-tof)
  set_tests_properties(cli.localize_depth_scored PROPERTIES FIXTURES_REQUIRED scenes
                       PASS_REGULAR_EXPRESSION "Localized 5 frames.*MOTA.*objects.jsonl.*topview.mp4")
  add_test(NAME cli.localize_stereo
           COMMAND vitruvian localize --stereo ${cli_out}/scenes/industry1/left ${cli_out}/scenes/industry1/right
                   --calib ${cli_out}/scenes/industry1/stereo.yml --config ${cli_out}/scenes/industry1/localize.toml
                   --no-progress --out ${cli_out}/localize-stereo)
  set_tests_properties(cli.localize_stereo PROPERTIES FIXTURES_REQUIRED scenes PASS_REGULAR_EXPRESSION "Localized 5 frames")
  add_test(NAME cli.localize_stereo_reference_clouds
           COMMAND vitruvian localize --stereo ${cli_out}/scenes/industry1/left ${cli_out}/scenes/industry1/right
                   --calib ${cli_out}/scenes/industry1/stereo.yml --config ${cli_out}/scenes/industry1/localize.toml
                   --reference ${cli_out}/scenes/industry1/reference/left.png ${cli_out}/scenes/industry1/reference/right.png
                   --max-frames 3 --no-video --write-clouds --no-progress --out ${cli_out}/localize-reference)
  set_tests_properties(cli.localize_stereo_reference_clouds PROPERTIES FIXTURES_REQUIRED scenes
                       PASS_REGULAR_EXPRESSION "Localized 3 frames")
  add_test(NAME cli.localize_clouds_written
           COMMAND ${CMAKE_COMMAND} -E cat ${cli_out}/localize-reference/clouds/000002.ply)
  set_tests_properties(cli.localize_clouds_written PROPERTIES DEPENDS cli.localize_stereo_reference_clouds
                       FIXTURES_REQUIRED scenes PASS_REGULAR_EXPRESSION "element vertex [1-9].*property float vx")
  vitruvian_expect_error(cli.localize_reference_missing "no-such-reference.png.*does not exist"
    localize --stereo ${cli_out}/scenes/industry1/left ${cli_out}/scenes/industry1/right
    --calib ${cli_out}/scenes/industry1/stereo.yml --reference ${cli_out}/no-such-reference.png ${cli_out}/no-such-reference.png
    --no-progress --no-video --out ${cli_out}/localize-bad)
  set_tests_properties(cli.localize_reference_missing PROPERTIES FIXTURES_REQUIRED scenes)
  add_test(NAME cli.disparity_pfm
           COMMAND vitruvian disparity ${cli_out}/scenes/industry1/left/000000.png ${cli_out}/scenes/industry1/right/000000.png
                   --out ${cli_out}/disparity/d.pfm)
  set_tests_properties(cli.disparity_pfm PROPERTIES FIXTURES_REQUIRED scenes PASS_REGULAR_EXPRESSION "d.pfm.*d.png")
  file(WRITE ${cli_out}/rig320.yml "%YAML:1.0\nimage_width: 320\nimage_height: 240\nfocal: 300.0\ncx: 160.0\ncy: 120.0\nbaseline: 0.1\n")
  vitruvian_expect_error(cli.localize_calibration_mismatch "calibration is for 320x240"
    localize --stereo ${cli_out}/scenes/industry1/left ${cli_out}/scenes/industry1/right --calib ${cli_out}/rig320.yml
    --no-progress --no-video --out ${cli_out}/localize-bad)
  set_tests_properties(cli.localize_calibration_mismatch PROPERTIES FIXTURES_REQUIRED scenes)
  vitruvian_expect_error(cli.localize_stereo_lengths_differ "left and right inputs have different lengths \\(5 and 1"
    localize --stereo ${cli_out}/scenes/industry1/left ${PROJECT_SOURCE_DIR}/tests/data/one-frame
    --calib ${cli_out}/scenes/industry1/stereo.yml --no-progress --out ${cli_out}/localize-bad)
  set_tests_properties(cli.localize_stereo_lengths_differ PROPERTIES FIXTURES_REQUIRED scenes)
  vitruvian_expect_error(cli.localize_depth_8bit "000000.png.*is 8-bit; depth images must be 16-bit"
    localize --depth ${PROJECT_SOURCE_DIR}/tests/data/one-frame --camera ${cli_out}/rig320.yml --no-progress --out ${cli_out}/localize-bad)
  file(MAKE_DIRECTORY ${cli_out}/clouds-truncated)
  file(WRITE ${cli_out}/clouds-truncated/000000.pcd "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 3\nHEIGHT 1\nPOINTS 3\nDATA ascii\n1 2 3\n4 5 6\n7\n")
  vitruvian_expect_error(cli.localize_truncated_pcd "000000.pcd.*truncated: its header claims 3 points"
    localize --cloud ${cli_out}/clouds-truncated --no-progress --out ${cli_out}/localize-bad)
  vitruvian_expect_error(cli.localize_cloud_reference_count "reference.*takes one CLOUD"
    localize --cloud ${cli_out}/clouds-truncated --reference ${cli_out}/a.pcd ${cli_out}/b.pcd
    --no-progress --out ${cli_out}/localize-bad)
  file(WRITE ${cli_out}/bad-zone.toml "[[safety.zone]]\nname = \"cell\"\nlevel = \"halt\"\ncircle = [0, 0, 1]\n")
  vitruvian_expect_error(cli.localize_bad_zone "bad-zone.toml.*safety.zone\\[0\\].level"
    localize --cloud ${cli_out}/clouds-truncated --config ${cli_out}/bad-zone.toml --no-progress --out ${cli_out}/localize-bad)
  add_test(NAME cli.bench_optim_quick_json
           COMMAND vitruvian bench optim --quick --json --runs 3 --seeds 1 --particles 50,100
                   --no-progress --out ${CMAKE_CURRENT_BINARY_DIR}/cli-test-out)
  set_tests_properties(cli.bench_optim_quick_json PROPERTIES
    PASS_REGULAR_EXPRESSION "\"levy5\".*\"mean_shift\".*\"kpf_vs_pf\".*\"throughput\"")
  # docs/results.md and the README's figure table are what scripts/results.py
  # makes of the benchmarks' JSON in docs/bench: never edited by hand.
  find_package(Python3 COMPONENTS Interpreter REQUIRED)
  include(${CMAKE_CURRENT_SOURCE_DIR}/reliability_tests.cmake)
  add_test(NAME docs.results_match_the_benchmarks_json
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/results.py --check)
endif()
