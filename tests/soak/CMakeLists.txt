# The kill -9 soak (deploy/soak-kill9.py) with N = 10 kills; label `soak`.
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME soak_kill9_n10
         COMMAND ${Python3_EXECUTABLE} ${LFDEM_SOURCE_DIR}/deploy/soak-kill9.py
                 --lfdemd $<TARGET_FILE:lfdemd> --kills 10 --seed 10)
set_tests_properties(soak_kill9_n10 PROPERTIES LABELS soak TIMEOUT 900
                     ENVIRONMENT "OMP_THREAD_LIMIT=1;OPENBLAS_NUM_THREADS=1")

# Issue 14's soak under load (server/tools/soak.cpp): 200 concurrent clients mixing submits,
# reads, event streams, cancels and malformed requests while jobs run; every acknowledged job
# is there afterwards, RSS and threads back within 10 % of their start, quick_check ok. 20 s
# here so CI fits; the documented figure is the 60 s run (server/README.md).
if(TARGET lfdemd_soak)
  add_test(NAME soak_load_200_clients
           COMMAND $<TARGET_FILE:lfdemd_soak> --lfdemd $<TARGET_FILE:lfdemd> --clients 200
                   --seconds 20 --warmup 5 --settle 60)
  set_tests_properties(soak_load_200_clients PROPERTIES LABELS soak TIMEOUT 300
                       ENVIRONMENT "OMP_THREAD_LIMIT=1;OPENBLAS_NUM_THREADS=1")
endif()
