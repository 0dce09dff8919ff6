# Writes the regression references of the figure checks from a scaling.json of the small tier:
#   cmake -DSCALING=build/runs/figdata/scaling/scaling.json -DOUT=data-small -P figures/make_references.cmake
# One file per figure, data-small/<fig>_reference.toml, in the tolerance format of
# granular-check (ctest/src/check.cpp): every diffusivity of the figure passes when it lies
# within max(its own 95% interval, RELATIVE of the reference); the claim quantities carry the
# band stated beside them below.
cmake_minimum_required(VERSION 3.25)
if(NOT SCALING OR NOT OUT)
  message(FATAL_ERROR "usage: cmake -DSCALING=<scaling.json> -DOUT=<dir> -P make_references.cmake")
endif()
# Reruns on the same build are bitwise identical; another compiler or CPU gives another chaotic
# trajectory, whose diffusivities differ within their statistical error (the ci95 band).
if(NOT RELATIVE)
  set(RELATIVE 0.10)
endif()
file(READ ${SCALING} doc)

function(json_get var)
  string(JSON value ERROR_VARIABLE err GET "${doc}" ${ARGN})
  if(err)
    set(value "")
  endif()
  set(${var} "${value}" PARENT_SCOPE)
endfunction()

# [[quantity]] for each scaled diffusivity (<component> of every homogeneous run and concave
# layer) that has a value.
function(append_diffusivities var component)
  set(text "${${var}}")
  string(JSON n LENGTH "${doc}" homogeneous)
  math(EXPR last "${n} - 1")
  foreach(i RANGE ${last})
    string(JSON key MEMBER "${doc}" homogeneous ${i})
    json_get(value homogeneous ${key} ${component} value)
    if(NOT value STREQUAL "" AND NOT value STREQUAL "null")
      string(APPEND text "\n[[quantity]]\nname = \"homogeneous ${key} ${component}\"\n"
             "path = \"homogeneous.${key}.${component}.value\"\nreference = ${value}\n"
             "relative = ${RELATIVE}\nci95 = \"auto\"\n")
    endif()
  endforeach()
  string(JSON n LENGTH "${doc}" concave)
  if(n GREATER 0)
    math(EXPR last "${n} - 1")
    foreach(i RANGE ${last})
      string(JSON case MEMBER "${doc}" concave ${i})
      string(JSON m LENGTH "${doc}" concave ${case} layers)
      if(m EQUAL 0)
        continue()
      endif()
      math(EXPR mlast "${m} - 1")
      foreach(j RANGE ${mlast})
        string(JSON layer MEMBER "${doc}" concave ${case} layers ${j})
        json_get(value concave ${case} layers ${layer} ${component} value)
        if(NOT value STREQUAL "" AND NOT value STREQUAL "null")
          string(APPEND text "\n[[quantity]]\nname = \"concave ${case} ${layer} ${component}\"\n"
                 "path = \"concave.${case}.layers.${layer}.${component}.value\"\nreference = ${value}\n"
                 "relative = ${RELATIVE}\nci95 = \"auto\"\n")
        endif()
      endforeach()
    endforeach()
  endif()
  set(${var} "${text}" PARENT_SCOPE)
endfunction()

# A claim quantity: path, then `ci95=<path>` (band = its 95% interval) or `absolute=<x>`.
function(append_claim var path band)
  set(text "${${var}}")
  string(REPLACE "." ";" keys "${path}")
  json_get(value ${keys})
  if(value STREQUAL "" OR value STREQUAL "null")
    message(FATAL_ERROR "${SCALING}: no value at ${path}")
  endif()
  string(REPLACE "=" ";" band_parts "${band}")
  list(GET band_parts 0 kind)
  list(GET band_parts 1 amount)
  if(kind STREQUAL "ci95")
    set(amount "\"${amount}\"")
  endif()
  string(APPEND text "\n[[quantity]]\nname = \"${path}\"\npath = \"${path}\"\nreference = ${value}\n"
         "${kind} = ${amount}\n")
  set(${var} "${text}" PARENT_SCOPE)
endfunction()

set(header "# Regression references, written by figures/make_references.cmake from\n# ${SCALING}\n# (regenerate: see data-small/README.md). Diffusivities: band max(ci95, ${RELATIVE} relative).\n")

set(fig3 "${header}")
append_diffusivities(fig3 D_yy_over_gdot_d2)
append_diffusivities(fig3 D_xx_over_gdot_d2)
append_claim(fig3 claims.Dxx_gt_Dyy.all.fraction absolute=0.15)
append_claim(fig3 claims.spread.yy.shear_rate_scaling.value ci95=claims.spread.yy.shear_rate_scaling.ci95)
append_claim(fig3 claims.spread.xx.shear_rate_scaling.value ci95=claims.spread.xx.shear_rate_scaling.ci95)
file(WRITE ${OUT}/fig3_reference.toml "${fig3}")

set(fig4 "${header}")
append_diffusivities(fig4 D_yy_over_d_sqrtT)
append_diffusivities(fig4 D_xx_over_d_sqrtT)
append_claim(fig4 claims.spread.yy.temperature_scaling.value ci95=claims.spread.yy.temperature_scaling.ci95)
append_claim(fig4 claims.spread.xx.temperature_scaling.value ci95=claims.spread.xx.temperature_scaling.ci95)
append_claim(fig4 claims.spread.yy.shear_minus_temperature.value ci95=claims.spread.yy.shear_minus_temperature.ci95)
append_claim(fig4 claims.spread.xx.shear_minus_temperature.value ci95=claims.spread.xx.shear_minus_temperature.ci95)
append_claim(fig4 claims.kinetic_theory_yy.carnahan_starling.slope_vs_phi.value ci95=claims.kinetic_theory_yy.carnahan_starling.slope_vs_phi.ci95)
append_claim(fig4 claims.kinetic_theory_yy.diverging.slope_vs_phi.value ci95=claims.kinetic_theory_yy.diverging.slope_vs_phi.ci95)
append_claim(fig4 claims.alpha_yy.concave.mean absolute=0.05)
file(WRITE ${OUT}/fig4_reference.toml "${fig4}")
message(STATUS "wrote ${OUT}/fig3_reference.toml and ${OUT}/fig4_reference.toml")
