# The kill -9 soak (deploy/soak-kill9.py) with N = 10 kills; label `soak`.
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME soak_kill9_n10
         COMMAND ${Python3_EXECUTABLE} ${LFDEM_SOURCE_DIR}/deploy/soak-kill9.py
                 --lfdemd $<TARGET_FILE:lfdemd> --kills 10 --seed 10)
set_tests_properties(soak_kill9_n10 PROPERTIES LABELS soak TIMEOUT 900
                     ENVIRONMENT "OMP_THREAD_LIMIT=1;OPENBLAS_NUM_THREADS=1")
