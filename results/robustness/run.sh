#!/usr/bin/env bash
# Regenerates the robustness studies of results/robustness/ (README.md there says what they show).
#
#   results/robustness/run.sh [BUILD_DIR]      (from anywhere; BUILD_DIR defaults to <repo>/build)
#
# Every study starts from scenarios/default.toml (25 deg initial tilt at 1.1 m, desired depth
# 0.6 m, controller L*, plane DOF). Each output folder is written atomically by slvs itself.
#   misalignment-<set>/  sweep: cross rotation about the camera y axis 0..5 deg x lateral offset
#                        along x 0..2 cm, s* from the model (task.desired = "model")
#   calibration-<set>/   sweep: focal scale fx = fy 0.7..1.3 x principal-point offset u0 0..40 px,
#                        s* from the model
#   basin-<set>-perfect/      basin: initial tilt about x and y, -80..80 deg (33 x 33), taught s*,
#                             60 s simulated (slow convergence under calibration error)
#   basin-<set>-calibration/  the same with fx = fy x 1.15, u0 + 20 px, v0 - 20 px
# <set>: points, decoupled, robust for the sweeps; every feature set for the basins
# (object_points on scenarios/object_points.toml, full-pose plant).
#   curvature-concave_cylinder/     sweep: working distance 0.2..0.9 m inside a pipe of radius
#                                   0.5 m (scenarios/concave_cylinder.toml), across Z0 = R
#   basin-points-concave_cylinder/  basin in that pipe at Z0 = 0.4 m (full-pose plant)
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
build_dir="${1:-$root/build}"
slvs="$build_dir/slvs"
[[ -x "$slvs" ]] || { echo "run.sh: $slvs not found; build first: cmake --build $build_dir -j2" >&2; exit 1; }
scenario="$root/scenarios/default.toml"
calibration=(--set errors.fx_scale=1.15 --set errors.fy_scale=1.15 --set errors.u0_offset=20
             --set errors.v0_offset=-20)

for set in points decoupled robust; do
  echo "== misalignment, $set" >&2
  "$slvs" sweep --scenario "$scenario" --set "task.features=\"$set\"" --set 'task.desired="model"' \
    --param 'errors.sensor_rotation_deg[1]=0:5:11' --param 'errors.sensor_translation[0]=0:0.02:11' \
    --out "$here/misalignment-$set"
  echo "== calibration, $set" >&2
  "$slvs" sweep --scenario "$scenario" --set "task.features=\"$set\"" --set 'task.desired="model"' \
    --param 'errors.fx_scale+errors.fy_scale=0.7:1.3:13' --param 'errors.u0_offset=0:40:9' \
    --out "$here/calibration-$set"
done

for set in plane3d points points_combination area_angles decoupled robust object_points; do
  if [[ $set == object_points ]]; then
    base=(--scenario "$root/scenarios/object_points.toml")
  else
    base=(--scenario "$scenario" --set "task.features=\"$set\"")
  fi
  echo "== basin, $set, perfect" >&2
  "$slvs" basin "${base[@]}" --set simulation.t_final=60 --out "$here/basin-$set-perfect"
  echo "== basin, $set, calibration error" >&2
  "$slvs" basin "${base[@]}" "${calibration[@]}" --set simulation.t_final=60 --out "$here/basin-$set-calibration"
done
# Non-planar object: the concave pipe of scenarios/concave_cylinder.toml (R = 0.5 m), working
# distance swept across the curvature limit Z0 = R, and its basin at Z0 = 0.4 m.
echo "== curvature limit, concave cylinder" >&2
"$slvs" sweep --scenario "$root/scenarios/concave_cylinder.toml" \
  --param 'task.desired_depth=0.2:0.9:15' --out "$here/curvature-concave_cylinder"
echo "== basin, points, concave cylinder" >&2
"$slvs" basin --scenario "$root/scenarios/concave_cylinder.toml" --set simulation.t_final=60 \
  --out "$here/basin-points-concave_cylinder"
"$root/results/robustness/summarise.py" "$here" >"$here/summary.md.tmp"
mv "$here/summary.md.tmp" "$here/summary.md"
