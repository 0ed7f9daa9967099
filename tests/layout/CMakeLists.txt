# The include direction, enforced: a source of one library that includes a header of a library it
# does not link must fail to compile. Each probe is an object library outside `all`; the CTest
# test builds it and expects failure (WILL_FAIL). The positive probe builds the same way and must
# succeed, so that a broken probe set-up cannot pass for an enforced rule.
function(navcal_layout_probe name library header expect_failure)
  set(source ${CMAKE_CURRENT_BINARY_DIR}/${name}.cpp)
  file(WRITE ${source} "#include \"${header}\"\nint navcal_layout_probe_${name} = 0;\n")
  add_library(${name} OBJECT EXCLUDE_FROM_ALL ${source})
  # The probe compiles as a source of `library` would: with its include roots and those it links.
  target_include_directories(${name} PRIVATE $<TARGET_PROPERTY:${library},INCLUDE_DIRECTORIES>)
  target_link_libraries(${name} PRIVATE $<TARGET_PROPERTY:${library},LINK_LIBRARIES>)
  add_test(NAME layout_${name}
           COMMAND ${CMAKE_COMMAND} --build ${PROJECT_BINARY_DIR} --target ${name})
  set_tests_properties(layout_${name} PROPERTIES WILL_FAIL ${expect_failure} LABELS layout
                       RESOURCE_LOCK navcal_layout_probe)
endfunction()

navcal_layout_probe(core_sees_core navcal_core core/base/error.hpp FALSE)
navcal_layout_probe(core_includes_sim navcal_core sim/scenario/scenario.hpp TRUE)
navcal_layout_probe(core_includes_tools navcal_core tools/report/report_html.hpp TRUE)
navcal_layout_probe(sim_sees_core navcal_sim core/evaluation/trajectory.hpp FALSE)
navcal_layout_probe(sim_includes_tools navcal_sim tools/pipeline/simulation_run.hpp TRUE)
navcal_layout_probe(report_includes_sim navcal_report sim/scenario/scenario.hpp TRUE)
navcal_layout_probe(report_includes_pipeline navcal_report tools/pipeline/simulation_run.hpp TRUE)
navcal_layout_probe(io_includes_report navcal_io tools/report/report_html.hpp TRUE)
navcal_layout_probe(pipeline_sees_report navcal_pipeline tools/report/report_html.hpp FALSE)
navcal_layout_probe(pipeline_includes_sweep navcal_pipeline tools/sweep/sweep_spec.hpp TRUE)
