# wbe_idl: the C types idlc generates from ros2.idl (ROS 2 messages) and wbe.idl (wbe's own),
# compiled into one static C library. Only service/ links it (docs/dds.md).
idlc_generate(TARGET wbe_idl_generated FILES
  ${CMAKE_CURRENT_SOURCE_DIR}/ros2.idl
  ${CMAKE_CURRENT_SOURCE_DIR}/wbe.idl
  ${CMAKE_CURRENT_SOURCE_DIR}/estimate.idl
  INCLUDES ${CMAKE_CURRENT_SOURCE_DIR})
add_library(wbe_idl STATIC)
add_library(wbe::idl ALIAS wbe_idl)
# The generated sources come through the INTERFACE target; compile them here only.
target_link_libraries(wbe_idl PRIVATE wbe_idl_generated PUBLIC CycloneDDS::ddsc)
target_include_directories(wbe_idl PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
set_target_properties(wbe_idl PROPERTIES POSITION_INDEPENDENT_CODE ON LINKER_LANGUAGE C)
