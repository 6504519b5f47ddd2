# locopush_mpc: the interior-point QP core (mpc/*.hpp, hand-written) and the solvers that
# codegen/generate_qp.py generates from the committed specs codegen/*.json at build time.
# Generated sources go to <build>/generated/mpc/generated/<stem>_qp.{hpp,cpp} and are
# included as "mpc/generated/<stem>_qp.hpp".

# locopush_generate_qp(<out_var> SPEC <spec.json> [DEPENDS <files>...])
# Adds the rule that generates one solver and sets <out_var> to its two output files.
# The stem is the last component of the spec's "namespace".
function(locopush_generate_qp out_var)
  cmake_parse_arguments(G "" "SPEC" "DEPENDS" ${ARGN})
  get_filename_component(spec ${G_SPEC} ABSOLUTE)
  file(READ ${spec} spec_json)
  string(JSON namespace GET "${spec_json}" namespace)
  string(REGEX REPLACE ".*::" "" stem ${namespace})
  set(generator ${PROJECT_SOURCE_DIR}/codegen/generate_qp.py)
  set(templates ${PROJECT_SOURCE_DIR}/codegen/templates/qp.hpp.in
                ${PROJECT_SOURCE_DIR}/codegen/templates/qp.cpp.in)
  set(dir ${CMAKE_BINARY_DIR}/generated/mpc/generated)
  set(outputs ${dir}/${stem}_qp.hpp ${dir}/${stem}_qp.cpp)
  add_custom_command(
    OUTPUT ${outputs}
    COMMAND ${Python3_EXECUTABLE} ${generator} --spec ${spec}
            --repo-root ${PROJECT_SOURCE_DIR} --out-dir ${dir}
    DEPENDS ${generator} ${templates} ${spec} ${G_DEPENDS}
    COMMENT "Generating the ${stem} QP solver"
    VERBATIM)
  set(${out_var} ${outputs} PARENT_SCOPE)
endfunction()

set(specs stage1 stage2 stage1_dt3ms stage2_dt3ms)
set(generated_sources)
foreach(spec ${specs})
  # The dt3ms specs extend the base specs, so they depend on every spec in codegen/.
  locopush_generate_qp(out SPEC ${PROJECT_SOURCE_DIR}/codegen/${spec}.json
                       DEPENDS ${PROJECT_SOURCE_DIR}/codegen/stage1.json
                               ${PROJECT_SOURCE_DIR}/codegen/stage2.json)
  list(APPEND generated_sources ${out})
endforeach()

add_library(locopush_mpc STATIC ${generated_sources})
target_include_directories(locopush_mpc PUBLIC ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(locopush_mpc PUBLIC Eigen3::Eigen)
locopush_embedded_target(locopush_mpc)
