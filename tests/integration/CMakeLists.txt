# Integration tests with real processes: the server on a free loopback port, worker
# processes, signals and kills, the database checked with the sqlite3 CLI.
if(NOT TARGET shearflow_worker OR NOT TARGET shearflow-server)
  return()
endif()

add_executable(integration_tests child_process.cpp cluster.cpp service_test.cpp fault_test.cpp
  boundary_test.cpp operations_test.cpp tls_test.cpp idle_exit_test.cpp)
target_link_libraries(integration_tests PRIVATE shearflow_worker GTest::gtest GTest::gtest_main)
target_compile_definitions(integration_tests PRIVATE
  SHEARFLOW_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
  SHEARFLOW_TEST_WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/work")
# The processes the tests start are built with them.
add_dependencies(integration_tests shearflow shearflow-server shearflow-worker)

# One ctest entry per test, so each carries its own labels and timeout; "slow" ones
# take more than about 30 s on a loaded two-core machine.
function(shearflow_integration_test name)
  set(labels integration ${ARGN})
  add_test(NAME integration.${name} COMMAND integration_tests --gtest_filter=Service.${name})
  set_tests_properties(integration.${name} PROPERTIES LABELS "${labels}" TIMEOUT 300)
endfunction()
# The same for the tests of another suite (Fault, Boundary): integration.SUITE.NAME.
function(shearflow_integration_suite_test suite name)
  set(labels integration ${ARGN})
  add_test(NAME integration.${suite}.${name} COMMAND integration_tests --gtest_filter=${suite}.${name})
  set_tests_properties(integration.${suite}.${name} PROPERTIES LABELS "${labels}" TIMEOUT 600)
endfunction()
shearflow_integration_test(SweepCompletesWithTwoWorkersAndResubmittingCreatesNothing)
shearflow_integration_test(KilledWorkersLeaseExpiresAndAnotherResumesFromCheckpointBitExactly)
shearflow_integration_test(AYieldRunEndedOnceDecidedCompletesWithItsSamplesBitExactly)
shearflow_integration_test(SignalledWorkerCheckpointsReleasesAndTheJobFinishesBitExactly)
shearflow_integration_test(KilledServerLosesNothingAcknowledgedAndWorkersCarryOn)
shearflow_integration_test(ResubmittedWithLaterTEndTheJobContinuesBitExactlyFromWhereItStopped)
shearflow_integration_test(ExtendedWhileRunningTheJobRunsOnToTheLaterTEndBitExactly)
shearflow_integration_test(StaleAttemptGets409AndMissingTokenGets401)
shearflow_integration_test(FrozenWorkerLosesItsLeaseGets409AndAbandonsTheJob)
shearflow_integration_test(ProjectionsRebuiltFromTheEventsEqualTheLiveOnes)
# Faults many times over, and the HTTP boundary of the real server (fault_test.cpp,
# boundary_test.cpp).
shearflow_integration_suite_test(Fault SlowWorkersKilledAtRandomPointsManyTimesStillFinishBitExactly slow)
shearflow_integration_suite_test(Fault SlowServerKilledDuringUploadsManyTimesLosesNothingAcknowledged slow)
shearflow_integration_suite_test(Fault SlowServerDownForAWhileWorkersSpoolRetryAndCatchUpWithoutDuplicates slow)
shearflow_integration_suite_test(Fault AZombieWorkerThatKeepsUploadingIsRefusedAndTheHeirsResultsStand)
shearflow_integration_suite_test(Fault TheDiskFullUnderTheDatabaseIs503KeepsWhatItHadAndRecovers slow)
shearflow_integration_suite_test(Operations SlowPreemptedOftenWithTheDefaultMaxAttemptsEveryJobStillCompletesBitExactly slow)
shearflow_integration_suite_test(Operations ACancelledJobIsRetriedWithTheCliAndResumesFromItsCheckpointBitExactly)
shearflow_integration_suite_test(Operations ABackupUnderLoadHoldsEveryAcknowledgedSampleAndRebuildsIdentically)
shearflow_integration_suite_test(Boundary ANonLoopbackAddressNeedsAllowRemote)
shearflow_integration_suite_test(Boundary TokensNeverReachTheLogs)
# HTTPS between hosts (tls_test.cpp): certificates made with the openssl CLI.
shearflow_integration_suite_test(Tls ASweepCompletesOverHttpsWithAWorkerAndTheCli)
shearflow_integration_suite_test(Tls AClientThatDoesNotTrustTheCertificateIsRefusedAndPlainHttpGetsNoAnswer)
shearflow_integration_suite_test(Tls BadCertificateOrKeyFilesStopTheServerNamingTheFlagAndTheFile)
shearflow_integration_suite_test(Tls ACertificateSignedByAPrivateCaIsTrustedThroughTheCa)
shearflow_integration_suite_test(Tls AnExpiredCertificateStartsWithAWarningAndClientsRefuseIt)
shearflow_integration_suite_test(Tls AllowRemoteWithoutTlsWarnsThatTokensCrossInClearText)
shearflow_integration_suite_test(IdleExit AWorkerWithExitWhenIdleFinishesTheQueueThenLeavesWithStatus0)
shearflow_integration_suite_test(IdleExit AWorkerOnAnEmptyQueueLeavesAfterItsIdleSeconds)

# The aggregate routes end to end (a real sweep; the t_l table against core/analysis).
add_executable(integration_aggregate_tests child_process.cpp cluster.cpp aggregate_e2e_test.cpp)
target_link_libraries(integration_aggregate_tests PRIVATE shearflow_worker shearflow_analysis
                      shearflow_core_json GTest::gtest GTest::gtest_main)
target_compile_definitions(integration_aggregate_tests PRIVATE
  SHEARFLOW_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
  SHEARFLOW_TEST_WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/work")
add_dependencies(integration_aggregate_tests shearflow shearflow-server shearflow-worker)
add_test(NAME integration.AggregatesEndToEnd COMMAND integration_aggregate_tests)
set_tests_properties(integration.AggregatesEndToEnd PROPERTIES LABELS "integration;slow" TIMEOUT 400)
