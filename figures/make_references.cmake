# Writes the regression references of the figure checks from a scaling.json of the small tier:
#   cmake -DSCALING=build/runs/figdata/scaling/scaling.json -DOUT=data-small -P figures/make_references.cmake
# One file per figure, data-small/<fig>_reference.toml, in the tolerance format of
# granular-check (ctest/src/check.cpp):
#   - the verdict of every claim the figure tests (`expect`: a changed verdict fails);
#   - every part of those claims' statistics, and (Figs. 3, 4) every scaled diffusivity of the
#     figure, within RELATIVE of the reference (default 1e-6): the small tier is deterministic
#     (one thread, fixed seeds), so the same build reproduces these to the last digit, and any
#     change of the trajectories or of the analysis (engine, seed, compiler, -march) fails them,
#     on purpose. The statistical bands of the claims live in figures/<fig>/tolerances.toml.
# The references hold for Release builds with GRANULAR_MARCH = x86-64-v3 (the default on CPUs
# with AVX2, FMA and BMI2); other builds skip the regression steps and say why.
cmake_minimum_required(VERSION 3.25)
if(NOT SCALING OR NOT OUT)
  message(FATAL_ERROR "usage: cmake -DSCALING=<scaling.json> -DOUT=<dir> -P make_references.cmake")
endif()
if(NOT RELATIVE)
  set(RELATIVE 1e-6)
endif()
file(READ ${SCALING} doc)

function(json_get var)
  string(JSON value ERROR_VARIABLE err GET "${doc}" ${ARGN})
  if(err)
    set(value "")
  endif()
  set(${var} "${value}" PARENT_SCOPE)
endfunction()

# One numeric quantity: a zero reference gets an additive mutation (negation and halving leave it
# unchanged) and an absolute band.
function(append_number var name path value)
  set(text "${${var}}")
  string(APPEND text "\n[[quantity]]\nname = \"${name}\"\npath = \"${path}\"\nreference = ${value}\n")
  if(value MATCHES "^-?0(\\.0*)?(e[-+]?[0-9]+)?$")
    string(APPEND text "absolute = 1e-12\nmutations = [\"add:1\"]\n")
  else()
    string(APPEND text "relative = ${RELATIVE}\n")
  endif()
  set(${var} "${text}" PARENT_SCOPE)
endfunction()

# Every scaled diffusivity <component> of the homogeneous runs and the concave layers.
function(append_diffusivities var component)
  set(text "${${var}}")
  foreach(flow homogeneous concave)
    string(JSON n LENGTH "${doc}" ${flow})
    if(n EQUAL 0)
      continue()
    endif()
    math(EXPR last "${n} - 1")
    foreach(i RANGE ${last})
      string(JSON key MEMBER "${doc}" ${flow} ${i})
      if(flow STREQUAL "homogeneous")
        json_get(value homogeneous ${key} ${component} value)
        if(NOT value STREQUAL "" AND NOT value STREQUAL "null")
          append_number(text "homogeneous ${key} ${component}"
                        "homogeneous.${key}.${component}.value" ${value})
        endif()
        continue()
      endif()
      string(JSON m LENGTH "${doc}" concave ${key} layers)
      if(m EQUAL 0)
        continue()
      endif()
      math(EXPR mlast "${m} - 1")
      foreach(j RANGE ${mlast})
        string(JSON layer MEMBER "${doc}" concave ${key} layers ${j})
        json_get(value concave ${key} layers ${layer} ${component} value)
        if(NOT value STREQUAL "" AND NOT value STREQUAL "null")
          append_number(text "concave ${key} ${layer} ${component}"
                        "concave.${key}.layers.${layer}.${component}.value" ${value})
        endif()
      endforeach()
    endforeach()
  endforeach()
  set(${var} "${text}" PARENT_SCOPE)
endfunction()

# A claim: its verdict, and every part's value (or the statistic's, for a one-part claim); the
# same for its alternatives (other g0 of the kinetic-theory claim). `at` is the claim's place in
# scaling.json as JSON keys (an alternative by its index), `prefix` its path in the tolerances,
# where parts and alternatives are named (granular-check looks elements up by name or id).
function(append_claim var at prefix)
  set(text "${${var}}")
  string(REPLACE "." ";" keys "${at}")
  json_get(id ${keys} id)
  if(id STREQUAL "")
    message(FATAL_ERROR "${SCALING}: no claim at ${prefix}")
  endif()
  json_get(verdict ${keys} verdict)
  string(APPEND text "\n[[quantity]]\nname = \"${id}: verdict\"\npath = \"${prefix}.verdict\"\n"
         "expect = \"${verdict}\"\n")
  json_get(parts ${keys} parts)
  if(parts STREQUAL "")
    json_get(value ${keys} statistic value)
    if(NOT value STREQUAL "" AND NOT value STREQUAL "null")
      json_get(name ${keys} statistic name)
      append_number(text "${id}: ${name}" "${prefix}.statistic.value" ${value})
    endif()
  else()
    string(JSON n LENGTH "${doc}" ${keys} parts)
    math(EXPR last "${n} - 1")
    foreach(k RANGE ${last})
      json_get(value ${keys} parts ${k} value)
      json_get(name ${keys} parts ${k} name)
      if(NOT value STREQUAL "" AND NOT value STREQUAL "null")
        append_number(text "${id}: ${name}" "${prefix}.parts.${name}.value" ${value})
      endif()
    endforeach()
  endif()
  json_get(alternatives ${keys} alternatives)
  if(NOT alternatives STREQUAL "")
    string(JSON n LENGTH "${doc}" ${keys} alternatives)
    math(EXPR last "${n} - 1")
    foreach(k RANGE ${last})
      json_get(alternative ${keys} alternatives ${k} id)
      append_claim(text "${at}.alternatives.${k}" "${prefix}.alternatives.${alternative}")
    endforeach()
  endif()
  set(${var} "${text}" PARENT_SCOPE)
endfunction()

set(header "# Regression references, written by figures/make_references.cmake from\n# ${SCALING}\n# (regenerate: see data-small/README.md). Verdicts exactly; values within ${RELATIVE} relative.\n")

set(claims_fig2 s_shaped_profiles strong_temperature_gradients inertial_number_ranges local_inertial_numbers
    time_scale_separation stationarity split_above_some_g)
set(claims_fig3 k_homogeneous anisotropy_xx_gt_yy dilute_growth shear_scaling_fails_with_gradient)
set(claims_fig4 temperature_scaling_better_yy temperature_scaling_better_xx kinetic_theory_ratio
    alpha_yy_diffusive Dxy_zero)
set(claims_figS alpha_xx_instantaneous_diffusive alpha_xx_time_averaged_superdiffusive_with_gradient)

foreach(fig fig2 fig3 fig4 figS)
  set(text "${header}")
  if(fig STREQUAL "fig3")
    append_diffusivities(text D_yy_over_gdot_d2)
    append_diffusivities(text D_xx_over_gdot_d2)
  elseif(fig STREQUAL "fig4")
    append_diffusivities(text D_yy_over_d_sqrtT)
    append_diffusivities(text D_xx_over_d_sqrtT)
  endif()
  foreach(claim IN LISTS claims_${fig})
    append_claim(text "claims.${claim}" "claims.${claim}")
  endforeach()
  file(WRITE ${OUT}/${fig}_reference.toml "${text}")
endforeach()
message(STATUS "wrote ${OUT}/fig2_reference.toml, fig3, fig4 and figS")
