include(GoogleTest)

# tempo_test(<name> SOURCES <files...> DEPS <targets...>): one GoogleTest binary, tests discovered by ctest.
function(tempo_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_compile_options(${name} PRIVATE ${TEMPO_WARNINGS})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE TEMPO_SOURCE_DIR="${TEMPO_SOURCE_DIR}")
  gtest_discover_tests(${name} WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} DISCOVERY_TIMEOUT 60)
endfunction()

tempo_test(test_core SOURCES test_json_reader.cpp test_atomic_file.cpp test_progress.cpp DEPS tempo_core)
tempo_test(test_configs SOURCES test_configs.cpp DEPS tempo_record tempo_prepare tempo_train tempo_run tempo_grid)

set(TEMPO_PYTHON /usr/bin/python3 CACHE FILEPATH "Debian's python3 with jsonschema, h5py, matplotlib, torch")
# lib/'s folders are layers: none includes a header of a folder above it (tests/test_layers.py).
add_test(NAME LibFoldersIncludeOnlyTheLayersBelowThem COMMAND ${TEMPO_PYTHON} tests/test_layers.py
         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
# Every shipped config validates against its schema, and the schemas reject the bad configs too.
add_test(NAME SchemasValidateShippedConfigsAndRejectBadOnes COMMAND ${TEMPO_PYTHON} tests/test_schemas.py
         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
tempo_test(test_hdf5 SOURCES test_hdf5.cpp test_recording.cpp DEPS tempo_data)
tempo_test(test_robot SOURCES test_robot_model.cpp test_plant.cpp DEPS tempo_sim)
tempo_test(test_control SOURCES test_observers.cpp test_bilateral.cpp test_device.cpp DEPS tempo_sim)

# MuJoCo (Debian's libmujoco-dev) is a test-only dependency: an independent check of the arm's dynamics.
find_package(mujoco REQUIRED)
tempo_test(test_mujoco SOURCES test_mujoco_crosscheck.cpp DEPS tempo_sim mujoco::mujoco)

# End-to-end checks of the tools on tiny inputs.
add_test(NAME TempoBilateralToolRunsAndRejectsBadInput
         COMMAND bash ${CMAKE_SOURCE_DIR}/tests/tools/test_tempo_bilateral.sh $<TARGET_FILE_DIR:tempo-bilateral> ${TEMPO_PYTHON}
         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
tempo_test(test_judge SOURCES test_judge.cpp DEPS tempo_record)
# The judge against people's labels on the held-out half of tests/judge_labels/ (docs/judge.md).
add_test(NAME JudgeAgreesWithPeopleOnTheHeldOutLabelsAsCalibrated
         COMMAND ${TEMPO_PYTHON} tests/test_judge_labels.py $<TARGET_FILE_DIR:tempo-evaluate>
         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
add_test(NAME TempoRecordToolRunsReproduciblyAndRejectsBadInput
         COMMAND bash ${CMAKE_SOURCE_DIR}/tests/tools/test_tempo_record.sh $<TARGET_FILE_DIR:tempo-record> ${TEMPO_PYTHON}
         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
add_test(NAME TempoRecordImportKeepsDataAndRejectsBrokenLogs
         COMMAND bash ${CMAKE_SOURCE_DIR}/tests/tools/test_tempo_record_import.sh $<TARGET_FILE_DIR:tempo-record> ${TEMPO_PYTHON} ${CMAKE_SOURCE_DIR}
         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})

# Datasets, models and training (the torch-dependent tests link tempo_train).
tempo_test(test_prepare SOURCES test_prepare.cpp DEPS tempo_prepare)
tempo_test(test_model SOURCES test_model.cpp DEPS tempo_train)
tempo_test(test_fused_lstm SOURCES test_fused_lstm.cpp DEPS tempo_train)
tempo_test(test_train SOURCES test_train.cpp DEPS tempo_train tempo_prepare)
add_test(NAME TempoTrainPipelineRunsInteroperatesWithPyTorchAndRejectsBadInput
         COMMAND bash ${CMAKE_SOURCE_DIR}/tests/tools/test_tempo_train.sh $<TARGET_FILE_DIR:tempo-train> ${TEMPO_PYTHON} ${CMAKE_SOURCE_DIR}
         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
tempo_test(test_rollout SOURCES test_rollout.cpp DEPS tempo_run)
tempo_test(test_device_udp SOURCES test_device_udp.cpp DEPS tempo_run)
add_dependencies(test_device_udp tempo_device_sim)
target_compile_definitions(test_device_udp PRIVATE TEMPO_SIM_DEVICE="$<TARGET_FILE:tempo_device_sim>")
# Device libraries for the device boundary's tests: the simulated Touch, one of another ABI, one that is none.
add_library(tempo_test_wrong_abi_device MODULE tools/wrong_abi_device.c)
target_include_directories(tempo_test_wrong_abi_device PRIVATE ${CMAKE_SOURCE_DIR}/lib)
add_dependencies(test_rollout tempo_device_sim tempo_test_wrong_abi_device tempo_fault_io)
target_compile_definitions(test_rollout PRIVATE TEMPO_SIM_DEVICE="$<TARGET_FILE:tempo_device_sim>"
                           TEMPO_WRONG_ABI_DEVICE="$<TARGET_FILE:tempo_test_wrong_abi_device>"
                           TEMPO_NOT_A_DEVICE="$<TARGET_FILE:tempo_fault_io>")
add_test(NAME TempoRunOverUdpToADeviceProcessHoldsWhenItDiesAndClosesItOnASignal
         COMMAND bash ${CMAKE_SOURCE_DIR}/tests/tools/test_device_udp.sh $<TARGET_FILE_DIR:tempo-run> ${TEMPO_PYTHON}
         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
add_test(NAME TempoRunToolWritesARolloutAndRejectsBadInput
         COMMAND bash ${CMAKE_SOURCE_DIR}/tests/tools/test_tempo_run.sh $<TARGET_FILE_DIR:tempo-run> ${TEMPO_PYTHON}
         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
tempo_test(test_grid SOURCES test_grid.cpp DEPS tempo_grid)
tempo_test(test_stages SOURCES test_stages.cpp DEPS tempo_grid tempo_prepare)
add_test(NAME TempoEvaluateGridShardsMergeAndRejectsBadInput
         COMMAND bash ${CMAKE_SOURCE_DIR}/tests/tools/test_tempo_evaluate.sh $<TARGET_FILE_DIR:tempo-evaluate> ${TEMPO_PYTHON}
         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
add_test(NAME AStudyRunsItsRecipesAsResumableJobsAndTabulatesThem
         COMMAND bash ${CMAKE_SOURCE_DIR}/tests/tools/test_study.sh $<TARGET_FILE_DIR:tempo-train> ${TEMPO_PYTHON} ${CMAKE_SOURCE_DIR}
         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
add_test(NAME MakeReproduceTrainsEverySeedJudgesThemAsOneEnsembleAndResumes
         COMMAND bash ${CMAKE_SOURCE_DIR}/tests/tools/test_reproduce.sh $<TARGET_FILE_DIR:tempo-train> ${TEMPO_PYTHON} ${CMAKE_SOURCE_DIR}
         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
add_test(NAME ATimeMapIsFittedFromACalibrationGridAndTellsTheModelItsCommand
         COMMAND bash ${CMAKE_SOURCE_DIR}/tests/tools/test_fit_time_map.sh $<TARGET_FILE_DIR:tempo-train> ${TEMPO_PYTHON} ${CMAKE_SOURCE_DIR}
         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
add_test(NAME PooledGridsCountEveryRowsModelsOnEveryGrid
         COMMAND bash ${CMAKE_SOURCE_DIR}/tests/tools/test_pool_grids.sh $<TARGET_FILE_DIR:tempo-train> ${TEMPO_PYTHON} ${CMAKE_SOURCE_DIR}
         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
add_test(NAME TempoTrainKilledAtAnyMomentResumesToTheSameWeights
         COMMAND bash ${CMAKE_SOURCE_DIR}/tests/tools/test_tempo_train_killed.sh $<TARGET_FILE_DIR:tempo-train> ${TEMPO_PYTHON}
         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
add_test(NAME EveryToolRejectsBadInputWithOneLineAnExitCodeAndNoOutput
         COMMAND bash ${CMAKE_SOURCE_DIR}/tests/tools/test_bad_inputs.sh $<TARGET_FILE_DIR:tempo-record> ${TEMPO_PYTHON} ${CMAKE_SOURCE_DIR}
         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
add_test(NAME EveryToolOnAFullDiskExitsFiveWithOneLineAndKeepsTheOlderFile
         COMMAND bash ${CMAKE_SOURCE_DIR}/tests/tools/test_disk_full.sh $<TARGET_FILE_DIR:tempo-record> ${TEMPO_PYTHON}
         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
set_tests_properties(EveryToolOnAFullDiskExitsFiveWithOneLineAndKeepsTheOlderFile PROPERTIES SKIP_RETURN_CODE 77)
# A test-only library that makes writes fail with EIO (tests/tools/fault_io.c), preloaded into the tools.
add_library(tempo_fault_io MODULE tools/fault_io.c)
target_link_libraries(tempo_fault_io PRIVATE ${CMAKE_DL_LIBS})
add_test(NAME EveryToolOnAnIoErrorExitsFiveWithOneLineAndKeepsTheOlderFile
         COMMAND bash ${CMAKE_SOURCE_DIR}/tests/tools/test_io_error.sh $<TARGET_FILE_DIR:tempo-record> ${TEMPO_PYTHON}
                 $<TARGET_FILE:tempo_fault_io>
         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
add_test(NAME ToolsKilledAtAnyMomentLeaveNothingOrWholeFilesAndEvaluationResumes
         COMMAND bash ${CMAKE_SOURCE_DIR}/tests/tools/test_tools_killed.sh $<TARGET_FILE_DIR:tempo-record> ${TEMPO_PYTHON}
         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
add_test(NAME TheCommittedModelsRunAndReproduceTheirDocumentedGrids
         COMMAND bash ${CMAKE_SOURCE_DIR}/tests/tools/test_committed_models.sh $<TARGET_FILE_DIR:tempo-run> ${TEMPO_PYTHON} ${CMAKE_SOURCE_DIR}
         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
add_test(NAME AStudyRunsAsSlurmJobArraysWithTheSameTablesAndResumesACancelledTraining
         COMMAND bash ${CMAKE_SOURCE_DIR}/tests/tools/test_slurm.sh $<TARGET_FILE_DIR:tempo-train> ${TEMPO_PYTHON} ${CMAKE_SOURCE_DIR}
         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
set_tests_properties(AStudyRunsAsSlurmJobArraysWithTheSameTablesAndResumesACancelledTraining PROPERTIES SKIP_RETURN_CODE 77)
