# Sourced helper (defines functions only, sets no shell options): how the suite's nodes run.
#   workspace mode: `ros2 run PKG EXE`, in the user's environment, chosen only when every node
#                   resolves through the ament index the user sourced (AMENT_PREFIX_PATH);
#   venv mode:      the .venv executables, in an environment cleaned of a sourced ROS so the
#                   Jazzy wheels are what runs (README "Running the nodes yourself").

# PKG/EXE of the nodes the run scripts start
AUV_NODES=(auv_sim_node/sim_node auv_los_guidance/los_guidance_node
           auv_fsmc_controller/fsmc_controller_node auv_bag_tools/recorder auv_live/scene_node
           auv_live/live_bridge)

auv_root() {  # the repository root
  (cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
}

auv_ament_resolve() {  # PKG EXE: print what `ros2 run PKG EXE` runs; 1: PKG not indexed, 2: no EXE
  local pkg="$1" exe="$2" prefix prefixes=()
  IFS=: read -ra prefixes <<< "${AMENT_PREFIX_PATH:-}"
  for prefix in "${prefixes[@]}"; do
    [ -n "$prefix" ] && [ -e "$prefix/share/ament_index/resource_index/packages/$pkg" ] || continue
    [ -x "$prefix/lib/$pkg/$exe" ] || return 2
    echo "$prefix/lib/$pkg/$exe"
    return 0
  done
  return 1
}

auv_workspace_problem() {  # print why workspace mode is not available (nothing when it is)
  local node rc
  if ! command -v ros2 >/dev/null 2>&1; then echo "no ros2 command on PATH"; return 0; fi
  for node in "${AUV_NODES[@]}"; do
    rc=0; auv_ament_resolve "${node%/*}" "${node#*/}" >/dev/null || rc=$?
    case "$rc" in
      1) echo "package ${node%/*} is not in the sourced ament index (AMENT_PREFIX_PATH)"; return 0 ;;
      2) echo "package ${node%/*} has no executable ${node#*/} in the sourced ament index"
         return 0 ;;
    esac
  done
}

_auv_under_ros() {  # DIR PREFIX...: is DIR inside one of the ROS prefixes (or /opt/ros)?
  local dir="$1" p; shift
  case "$dir" in /opt/ros/*) return 0 ;; */ros_*.libs) return 0 ;; esac
  [ -f "${dir%/lib}/pyvenv.cfg" ] && return 0  # <venv>/lib: a wheels bootstrapper put it there
  for p in "$@"; do
    case "$p" in ""|/|/usr|/usr/local) continue ;; esac
    case "$dir" in "$p"|"$p"/*) return 0 ;; esac
  done
  return 1
}

auv_clean_env() {  # drop what a sourced ROS (or another venv's bootstrapper) put in the environment
  local venv v part prefixes=() parts=() kept=() dropped=()
  venv="$(auv_root)/.venv"
  IFS=: read -ra prefixes <<< "${AMENT_PREFIX_PATH:-}:${COLCON_PREFIX_PATH:-}:${CMAKE_PREFIX_PATH:-}"
  if [ -n "${LD_LIBRARY_PATH:-}" ]; then
    IFS=: read -ra parts <<< "$LD_LIBRARY_PATH"
    for part in "${parts[@]}"; do
      if [ -n "$part" ] && ! _auv_under_ros "$part" "${prefixes[@]}"; then kept+=("$part"); fi
    done
    if [ "${#kept[@]}" != "${#parts[@]}" ]; then
      dropped+=("LD_LIBRARY_PATH(ROS entries)")
      if [ "${#kept[@]}" = 0 ]; then unset LD_LIBRARY_PATH
      else LD_LIBRARY_PATH="$(IFS=:; echo "${kept[*]}")"; export LD_LIBRARY_PATH; fi
    fi
  fi
  # the bootstrapper's guard goes with its LD_LIBRARY_PATH (docs/ros2_wheels.md); ROS_DOMAIN_ID, ROS_LOG_DIR,
  # RMW_IMPLEMENTATION and the discovery settings stay
  for v in PYTHONPATH PYTHONHOME PYTHONSTARTUP PYTHONUSERBASE AMENT_PREFIX_PATH \
           AMENT_CURRENT_PREFIX COLCON_PREFIX_PATH CMAKE_PREFIX_PATH ROS_DISTRO ROS_VERSION \
           ROS_PYTHON_VERSION ROS_PACKAGE_PATH _ROS_WHEELS_BOOTSTRAP_COMPLETE; do
    [ -n "${!v+x}" ] || continue
    [ "$v" = AMENT_PREFIX_PATH ] && [ "$AMENT_PREFIX_PATH" = "$venv" ] || dropped+=("$v")
    unset "$v"
  done
  export AMENT_PREFIX_PATH="$venv"  # get_package_share_directory finds the wheels (docs/ros2_wheels.md)
  case "$PATH" in "$venv/bin:"*) ;; *) export PATH="$venv/bin:$PATH" ;; esac
  AUV_CLEANED="${dropped[*]:-nothing}"
}

auv_enter_mode() {  # REQUEST(auto|venv|workspace) WHO: set AUV_RUN_MODE, announce it; 2: impossible
  local req="$1" who="$2" why sim
  why="$(auv_workspace_problem)"
  if [ "$req" = workspace ] && [ -n "$why" ]; then
    echo "$who: workspace mode requested (--workspace), but $why. Build and source it first:" >&2
    echo "  $(auv_root)/scripts/build_ws.sh && source $(auv_root)/ros2_ws/install/setup.bash" >&2
    return 2
  fi
  if [ "$req" != venv ] && [ -z "$why" ]; then
    AUV_RUN_MODE=workspace
    sim="$(auv_ament_resolve auv_sim_node sim_node)"
    echo "$who: workspace mode: ros2 run ($(command -v ros2)), packages from ${sim%/lib/*}" >&2
    return 0
  fi
  AUV_RUN_MODE=venv
  [ "$req" = venv ] && why="--venv given"
  auv_clean_env
  echo "$who: venv mode: $(auv_root)/.venv executables ($why; removed from the environment:" \
       "$AUV_CLEANED)" >&2
}
