# The installed package used from outside the tree (CTest `install.consumer`):
#   cmake -DBUILD_DIR=... -DSOURCE_DIR=... -DPYTHON=... -DPYTHON_DIR=... -DCXX=... [-DLAUNCHER=...] -P test_install.cmake
# 1. `cmake --install` the build tree into a temporary prefix (installs what is built;
#    compiles nothing);
# 2. only public headers are there, and the config, the libraries, the executable, the
#    schemas and the example data;
# 3. examples/consumer/ configured with find_package(cafes), built (one file) and run:
#    sag, plan + verify, design;
# 4. `import cafes` from the prefix gives the lab rig's 2.5 mm.
set(work ${BUILD_DIR}/install-test)
set(prefix ${work}/prefix)
file(REMOVE_RECURSE ${work})

function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  set(run_output "${out}" PARENT_SCOPE)
endfunction()

run(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})

foreach(f include/cafes/cafes.hpp include/cafes/models/sag.hpp include/cafes/planner/motion/plan.hpp
          include/cafes/planner/design/design.hpp include/cafes/core/json_view.hpp
          lib/cmake/cafes/cafesConfig.cmake lib/cmake/cafes/cafesConfigVersion.cmake lib/cmake/cafes/cafesTargets.cmake
          lib/libcafes_core.a lib/libcafes_models.a lib/libcafes_motion.a lib/libcafes_design.a bin/cafes
          share/cafes/schemas/schedule.schema.json share/cafes/rigs/epfl-1.5m.json
          share/cafes/scenarios/mixed-mode-lab.json share/cafes/greenhouses/tunnel-4x2.json)
  if(NOT EXISTS ${prefix}/${f})
    message(FATAL_ERROR "not installed: ${f}")
  endif()
endforeach()
foreach(internal models/detail planner/motion/engine planner/design/nlp planner/design/pipeline)
  if(EXISTS ${prefix}/include/cafes/${internal})
    message(FATAL_ERROR "internal headers installed: include/cafes/${internal}")
  endif()
endforeach()

run(${prefix}/bin/cafes --version)
message(STATUS "${run_output}")

set(launcher)
if(LAUNCHER)
  set(launcher -DCMAKE_CXX_COMPILER_LAUNCHER=${LAUNCHER})
endif()
run(${CMAKE_COMMAND} -S ${SOURCE_DIR}/examples/consumer -B ${work}/consumer -DCMAKE_BUILD_TYPE=Release
    -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_CXX_COMPILER=${CXX} ${launcher})
run(${CMAKE_COMMAND} --build ${work}/consumer)
run(${work}/consumer/consumer ${prefix}/share/cafes)
message(STATUS "${run_output}")

if(PYTHON_DIR)
  run(${CMAKE_COMMAND} -E chdir ${work} ${CMAKE_COMMAND} -E env PYTHONPATH=${prefix}/${PYTHON_DIR} ${PYTHON} -c
      "import cafes, os; assert cafes.__file__.startswith('${prefix}'), cafes.__file__; d = cafes.sag('${prefix}/share/cafes/rigs/epfl-1.5m.json', at=[0.643, 0.857]); assert abs(d['max_sag_m'] * 1000 - 2.5) < 0.05, d['max_sag_m']; print('python', cafes.__version__, round(d['max_sag_m'] * 1000, 2), 'mm')")
  message(STATUS "${run_output}")
endif()
file(REMOVE_RECURSE ${work})
