# Sources, config files and result writers; images and plots through OpenCV.
vitruvian_module(io
  SOURCES atomic_file.cpp line_plot.cpp frame_source.cpp cv_storage.cpp toml_fields.cpp video_writer.cpp
          jsonl_writer.cpp json_fields.cpp lzf.cpp
  DEPS vitruvian::core tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json ${OpenCV_LIBS}
  TESTS atomic_file_test.cpp line_plot_test.cpp frame_source_test.cpp jsonl_writer_test.cpp
        toml_fields_test.cpp readers_test.cpp lzf_test.cpp
)
target_include_directories(vitruvian_io PUBLIC ${OpenCV_INCLUDE_DIRS})
