# File formats: HDF5/XDMF fields, the CSVs, PNG frames, lineage.toml, checkpoint reports.
add_library(nigori_io STATIC field_writer.cpp field_reader.cpp diagnostics_writer.cpp deposit_writer.cpp
                             front_writer.cpp energy_writer.cpp lineage.cpp inspect.cpp frame_writer.cpp
                             text_file.cpp)
target_include_directories(nigori_io PUBLIC ${PROJECT_SOURCE_DIR})
# FindHDF5 (CMake >= 3.19) defines hdf5::hdf5; older module versions only set variables.
if(TARGET hdf5::hdf5)
  set(NIGORI_HDF5_TARGET hdf5::hdf5)
else()
  add_library(nigori_hdf5 INTERFACE)
  target_include_directories(nigori_hdf5 INTERFACE ${HDF5_C_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS})
  target_compile_definitions(nigori_hdf5 INTERFACE ${HDF5_C_DEFINITIONS} ${HDF5_DEFINITIONS})
  target_link_libraries(nigori_hdf5 INTERFACE ${HDF5_C_LIBRARIES})
  set(NIGORI_HDF5_TARGET nigori_hdf5)
endif()
target_link_libraries(nigori_io PUBLIC nigori_core nigori_case nigori_replay nigori_render ${NIGORI_HDF5_TARGET} fmt::fmt
                                       spdlog::spdlog
                                PRIVATE nigori_warnings)
