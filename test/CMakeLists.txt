# Host-side tests. The tree mirrors the source tree: test/firmware/..., test/mpc/..., test/hal/...
add_subdirectory(support)
add_subdirectory(tools)
foreach(dir firmware mpc hal sim bench integration)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
