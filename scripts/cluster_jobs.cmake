# The job scripts of a tier for a Slurm cluster (`make cluster-jobs TIER=paper ENGINE=lammps`):
#   cmake -DBUILD=<configured build folder> -DOUT=<folder> [-DRATE=<particle-steps/s per core>]
#         [-DBENCH=<bench.txt>] -P scripts/cluster_jobs.cmake
# reads the build's tests (ctest --show-only=json-v1), takes every case's run step
# (figdata.<case>.run) and the run steps it needs (its FIXTURES_REQUIRED: the homogeneous state a
# concave run starts from, the previous g of its continuation), and orders the cases in levels:
# a case's level is one more than the highest level of the cases it needs. It writes into OUT:
#   level_<k>.txt   the cases of level k, one per line
#   case.sbatch     one array task: the case's run and analyses (ctest -R '^figdata\.<case>\.',
#                   the fixtures left out: the levels before it made them)
#   finish.sbatch   the scaling, the figures, the checks and the document once every level is done
#   submit.sh       sbatch of level 0 as an array, each next level an array that starts after the
#                   one before it ends well (--dependency=afterok), then finish.sbatch
#   cost.txt        per case: particles, steps and the core-hours it costs at RATE
#   deps.txt        per case, the cases it needs
#   README.md       how to run them, bring the results back and redraw
# RATE: LAMMPS's particle-steps per second on one core, from BENCH (the LAMMPS row of `make
# bench`'s bench.txt) unless given; the estimate takes the ranks as perfectly efficient.
cmake_minimum_required(VERSION 3.25)
if(NOT BUILD OR NOT OUT)
  message(FATAL_ERROR "usage: cmake -DBUILD=<build folder> -DOUT=<folder> [-DRATE=<ps/s>] [-DBENCH=<bench.txt>] -P cluster_jobs.cmake")
endif()
if(NOT EXISTS ${BUILD}/CTestTestfile.cmake)
  message(FATAL_ERROR "${BUILD}: not a configured build folder (no CTestTestfile.cmake)")
endif()
find_program(AWK NAMES awk mawk gawk REQUIRED)

if(NOT RATE AND BENCH AND EXISTS ${BENCH})
  file(STRINGS ${BENCH} rows REGEX "^LAMMPS +1 ")
  if(rows)
    list(GET rows 0 row)
    string(REGEX REPLACE " +" ";" cols "${row}")
    list(GET cols 6 RATE)
    set(rate_source "the LAMMPS serial row of ${BENCH}")
  endif()
endif()
if(NOT RATE)
  set(RATE 1.3e7)
  set(rate_source "a default of 1.3e7 (no bench.txt: run make bench for this machine's)")
elseif(NOT rate_source)
  set(rate_source "RATE given")
endif()

execute_process(COMMAND ${CMAKE_CTEST_COMMAND} --test-dir ${BUILD} --show-only=json-v1
                OUTPUT_VARIABLE json RESULT_VARIABLE rc ERROR_QUIET)
if(NOT rc STREQUAL "0")
  message(FATAL_ERROR "ctest --show-only=json-v1 failed in ${BUILD}")
endif()
string(JSON ntests LENGTH "${json}" tests)
math(EXPR last "${ntests} - 1")
set(cases)
foreach(i RANGE ${last})
  string(JSON name GET "${json}" tests ${i} name)
  if(NOT name MATCHES "^figdata\\.(.+)\\.run$")
    continue()
  endif()
  set(case ${CMAKE_MATCH_1})
  list(APPEND cases ${case})
  set(deps_${case})
  string(JSON nprops ERROR_VARIABLE err LENGTH "${json}" tests ${i} properties)
  if(NOT err AND nprops GREATER 0)
    math(EXPR plast "${nprops} - 1")
    foreach(p RANGE ${plast})
      string(JSON pname GET "${json}" tests ${i} properties ${p} name)
      if(pname STREQUAL "FIXTURES_REQUIRED")
        string(JSON nv LENGTH "${json}" tests ${i} properties ${p} value)
        math(EXPR vlast "${nv} - 1")
        foreach(v RANGE ${vlast})
          string(JSON fixture GET "${json}" tests ${i} properties ${p} value ${v})
          if(fixture MATCHES "^figdata\\.(.+)\\.run$")
            list(APPEND deps_${case} ${CMAKE_MATCH_1})
          endif()
        endforeach()
      endif()
    endforeach()
  endif()
  # The --set values of the command, for the cost.
  string(JSON ncmd LENGTH "${json}" tests ${i} command)
  math(EXPR clast "${ncmd} - 1")
  set(sets_${case})
  foreach(c RANGE ${clast})
    string(JSON arg GET "${json}" tests ${i} command ${c})
    if(arg MATCHES "^(cell\\.size|particles\\.phi|run\\.strain_prepare|run\\.strain_measure|run\\.strain_compress|run\\.dt_over_tc|flow\\.shear_rate|initial\\.tile)=(.*)$")
      string(REPLACE "." "_" key "${CMAKE_MATCH_1}")
      set(${key}_${case} "${CMAKE_MATCH_2}")
    endif()
  endforeach()
endforeach()
list(LENGTH cases ncases)
if(ncases EQUAL 0)
  message(FATAL_ERROR "${BUILD}: no figdata.<case>.run step (is it a build of a figure tier, not FROM=archive?)")
endif()

# Levels: a case after every case it needs.
foreach(case IN LISTS cases)
  set(level_${case} "")
endforeach()
set(changed TRUE)
set(rounds 0)
while(changed)
  set(changed FALSE)
  math(EXPR rounds "${rounds} + 1")
  if(rounds GREATER 200)
    message(FATAL_ERROR "the run steps' fixtures form a cycle")
  endif()
  foreach(case IN LISTS cases)
    if(NOT level_${case} STREQUAL "")
      continue()
    endif()
    set(level 0)
    set(ready TRUE)
    foreach(dep IN LISTS deps_${case})
      if("${level_${dep}}" STREQUAL "")
        set(ready FALSE)
        break()
      endif()
      math(EXPR after "${level_${dep}} + 1")
      if(after GREATER level)
        set(level ${after})
      endif()
    endforeach()
    if(ready)
      set(level_${case} ${level})
      set(changed TRUE)
    endif()
  endforeach()
endwhile()
set(max_level 0)
foreach(case IN LISTS cases)
  if("${level_${case}}" STREQUAL "")
    message(FATAL_ERROR "case ${case} needs a run step the build does not have: ${deps_${case}}")
  endif()
  if(level_${case} GREATER max_level)
    set(max_level ${level_${case}})
  endif()
endforeach()

file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT})
# Cost per case (awk: CMake has no floating point): particles from the cell and phi (mean d^3 of
# diameters uniform in [0.9, 1.1] d is 1.01 d^3), steps from the strains, the shear rate and dt.
set(cost_lines "# case level particles steps core_hours (at ${RATE} particle-steps/s per core, ${rate_source})\n")
foreach(level RANGE ${max_level})
  set(list_text "")
  foreach(case IN LISTS cases)
    if(NOT level_${case} EQUAL level)
      continue()
    endif()
    string(APPEND list_text "${case}\n")
    set(size "${cell_size_${case}}")
    string(REGEX REPLACE "[][ ]" "" size "${size}")
    string(REPLACE "," ";" size "${size}")
    list(LENGTH size nsize)
    if(NOT nsize EQUAL 3)
      set(size 10 10 10)
    endif()
    list(GET size 0 lx)
    list(GET size 1 ly)
    list(GET size 2 lz)
    foreach(key particles_phi:0.55 run_strain_prepare:0 run_strain_measure:0 run_strain_compress:0.5 run_dt_over_tc:0.04 flow_shear_rate:1e-3)
      string(REPLACE ":" ";" kv "${key}")
      list(GET kv 0 k)
      list(GET kv 1 default)
      if("${${k}_${case}}" STREQUAL "")
        set(${k} ${default})
      else()
        set(${k} ${${k}_${case}})
      endif()
    endforeach()
    execute_process(COMMAND ${AWK} "BEGIN { n = ${particles_phi} * ${lx} * ${ly} * ${lz} / (3.14159265 / 6 * 1.01); steps = (${run_strain_prepare} + ${run_strain_measure} + ${run_strain_compress}) / (${flow_shear_rate} * ${run_dt_over_tc} * 2.2360680); printf \"%d %d %.3g\", n, steps, n * steps / ${RATE} / 3600 }"
                    OUTPUT_VARIABLE numbers OUTPUT_STRIP_TRAILING_WHITESPACE)
    string(APPEND cost_lines "${case} ${level} ${numbers}\n")
  endforeach()
  file(WRITE ${OUT}/level_${level}.txt "${list_text}")
  string(REGEX MATCHALL "\n" lines "${list_text}")
  list(LENGTH lines n_${level})
endforeach()
file(WRITE ${OUT}/cost.txt "${cost_lines}")
set(deps_text "# case: the cases whose run steps it needs (its level is after theirs)\n")
foreach(case IN LISTS cases)
  list(JOIN deps_${case} " " d)
  string(APPEND deps_text "${case}: ${d}\n")
endforeach()
file(WRITE ${OUT}/deps.txt "${deps_text}")
execute_process(COMMAND ${AWK} "!/^#/ { t += $5; n += 1 } END { printf \"%.4g core-hours over %d cases\", t, n }" ${OUT}/cost.txt
                OUTPUT_VARIABLE total OUTPUT_STRIP_TRAILING_WHITESPACE)

file(WRITE ${OUT}/case.sbatch "#!/bin/bash
# One case of the tier: its run step and its analyses, in the shared build folder.
#   sbatch --array=0-<n-1> case.sbatch level_<k>.txt
#SBATCH --job-name=granular-case
#SBATCH --output=%x-%A_%a.out
set -euo pipefail
cases_file=\"\$1\"
mapfile -t cases < \"\$cases_file\"
case_name=\"\${cases[\${SLURM_ARRAY_TASK_ID:-0}]}\"
echo \"case \${case_name} (\${cases_file}, task \${SLURM_ARRAY_TASK_ID:-0})\"
# The fixtures (the states this case starts from) were made by the levels before: -FA leaves
# them out; the case's own steps run in their order.
ctest --test-dir '${BUILD}' -FA '.*' -R \"^figdata\\\\.\${case_name}\\\\.\" --output-on-failure
")
file(WRITE ${OUT}/finish.sbatch "#!/bin/bash
# The tier's scaling, figures, checks and document once every case has run (no run step again).
#SBATCH --job-name=granular-finish
#SBATCH --output=%x-%j.out
set -euo pipefail
ctest --test-dir '${BUILD}' -FA '^figdata\\\\..*\\\\.run$' -E '^figdata\\\\..*\\\\.run$' -L figure --output-on-failure
")
set(submit "#!/bin/bash
# Submits the tier: level 0 as an array, each next level when the one before has ended well,
# then the finishing job. Extra sbatch options (account, partition, time, the ranks of each task
# for LAUNCH) go in SBATCH_OPTS, e.g. SBATCH_OPTS='--account=x --ntasks=64 --time=48:00:00'.
set -euo pipefail
cd \"\$(dirname \"\$0\")\"
dependency=''
")
foreach(level RANGE ${max_level})
  math(EXPR top "${n_${level}} - 1")
  string(APPEND submit "job=\$(sbatch --parsable \${SBATCH_OPTS:-} \${dependency} --array=0-${top} case.sbatch level_${level}.txt)
echo \"level ${level}: ${n_${level}} cases, job \${job}\"
dependency=\"--dependency=afterok:\${job}\"
")
endforeach()
string(APPEND submit "job=\$(sbatch --parsable \${SBATCH_OPTS:-} \${dependency} finish.sbatch)
echo \"finish: job \${job}\"
")
file(WRITE ${OUT}/submit.sh "${submit}")
file(CHMOD ${OUT}/submit.sh ${OUT}/case.sbatch ${OUT}/finish.sbatch
     PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
math(EXPR nlevels "${max_level} + 1")
file(WRITE ${OUT}/README.md "# Cluster jobs of ${BUILD}

${ncases} cases in ${nlevels} levels (a case after the states it starts from: the homogeneous
state of a concave run, the previous g of its continuation). Estimated cost: ${total} at
${RATE} particle-steps per second per core (${rate_source}; the ranks of a task taken as perfectly
efficient, so this is a lower bound), per case in `cost.txt`.

1. The build folder (`${BUILD}`) must be on a file system every node sees, configured with the
   launcher of the cluster: `make cluster-jobs TIER=<tier> ENGINE=lammps LAUNCH='srun -n 64'`.
2. `SBATCH_OPTS='--account=... --ntasks=64 --time=...' ./submit.sh`: level 0 as a job array, each
   next level after the one before has ended well (`--dependency=afterok`), then `finish.sbatch`
   (scaling, figures, checks, document: `${BUILD}/paper/reproduction.html`).
3. A failed task: fix, then `sbatch --array=<i> case.sbatch level_<k>.txt` and the later levels.
4. To bring the results back: the analysed outputs of every case are in `${BUILD}/runs/figdata/<case>/`
   (diffusion.json, profiles.json, msd tables, timing.txt, lammps_run.json); copy them without the
   trajectories into an archive of the `data-resolved/figdata/<case>/` layout, and redraw with
   `make figures TIER=resolved FROM=archive` pointed at it (GRANULAR_FROM_ARCHIVE).
")
message(STATUS "${OUT}: ${ncases} cases in ${nlevels} levels, ${total}")
