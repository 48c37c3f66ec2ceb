#!/usr/bin/env bash
# Mutation check of the suite's central checks: each mutation below breaks one
# check the product relies on (the Hurwitz test, the k-set verdict, the vertex
# bound, the supervisor's controllability, the digest comparison, the model
# digest binding, the servo clip, the keep elements, the detection band and its
# distance bound, the observer test of compositional nonconflict, the priority
# certificate's check (b), the pair safety specification, the own supervisors'
# separation from the starts, the run summary's pair separation, the in-cell
# acceleration bound, the switch blends, the time-to-ring-1 bound, the obstacle
# certificate, the leader's hold drag limit and the hold's wind figure) in a copy of the tree, rebuilds only the test that should notice, and
# requires that test to FAIL. A mutation that survives means the suite cannot
# see that check break: the script then exits 1.
#
# Usage: scripts/mutation-check.sh [WORK_DIR]   (default: a fresh temp dir;
#   a copy of the tracked tree built there: the first build is most of the time)
#        scripts/mutation-check.sh --in-place BUILD_DIR
#   (CI, on its clean clone: mutates this checkout's files one at a time and
#   rebuilds BUILD_DIR, a build configured from it, so no second full build;
#   refused with uncommitted changes to tracked files; the file being mutated
#   is restored on any exit)
# MUTATIONS=REGEX runs only the mutants whose name matches.
set -euo pipefail
src="$(cd "$(dirname "$0")/.." && pwd)"
if [ "${1:-}" = "--in-place" ]; then
  [ -f "${2:-}/CMakeCache.txt" ] || { echo "mutation-check: --in-place needs a configured build folder" >&2; exit 2; }
  build="$(cd "$2" && pwd)"
  grep -qx "CMAKE_HOME_DIRECTORY:INTERNAL=$src" "$build/CMakeCache.txt" ||
    { echo "mutation-check: $build is not a build of $src" >&2; exit 2; }
  (cd "$src" && git diff --quiet HEAD --) ||
    { echo "mutation-check: --in-place refuses a checkout with uncommitted changes (they could be lost with a mutant)" >&2; exit 2; }
  tree="$src"
  work="$(mktemp -d /tmp/hfc-mutation.XXXXXX)"
else
  work="${1:-$(mktemp -d /tmp/hfc-mutation.XXXXXX)}"
  tree="$work/src" build="$work/build"
  mkdir -p "$tree"
  # The tracked tree only (no build outputs), as a clean clone would have it.
  (cd "$src" && git ls-files -z | xargs -0 tar cf -) | tar xf - -C "$tree"
  cmake -S "$tree" -B "$build" -DCMAKE_BUILD_TYPE=Release -DHFC_BUILD_BENCHMARKS=OFF > "$work/configure.log"
fi
mutating=""  # the file holding a mutant now (its original beside it as .orig)
restore() { if [ -n "$mutating" ] && [ -f "$mutating.orig" ]; then mv "$mutating.orig" "$mutating" && touch "$mutating"; fi; }
trap restore EXIT

# name | file | original text | mutated text | test binary | gtest filter  (no "|" inside a field)
mutations=(
  "hurwitz_test|analysis/gain_certificate.cpp|if (!(ev[i].real() < -kMarginalTolerance * std::max(1.0, std::abs(ev[i])))) j.stable = false;|if (false) j.stable = false;|test_analysis|HurwitzCertificate.*:GainCertificate.*"
  "k_set_order|analysis/characteristic_loci.cpp|{ return a.k < b.k; }|{ return a.k > b.k; }|test_analysis|GainCertificate.*:GeneralisedNyquist.*"
  "vertex_bound|flight/gain_set.cpp|if (size > f.v_max_m_s + tol)|if (size > 1e300)|test_flight|GainSetLoader.*"
  "controllability|analysis/des_verification.cpp|        v.controllable = false;|        v.controllable = true;|test_des|*"
  "digest_comparison|flight/gain_set.cpp|if (stated != actual)|if (false)|test_flight|GainSetLoader.*"
  "model_digest_binding|flight/airframe.cpp|if (v.model_digest != a.model_digest)|if (false)|test_flight|GainSetBinding.*"
  "servo_clip|flight/regulation_layer.cpp|if (u > limit) return u = limit, true;|if (false) return u = limit, true;|test_flight|RegulationLayer.*:Chapter*"
  "link_tag|flight/link_auth.cpp|if (crypto_auth_verify(tag, bytes, n, p->key.data()) != 0) return LinkRejection::BadTag;|if (false) return LinkRejection::BadTag;|test_flight|UdpLink.*:LinkAuthenticator.*"
  "feedforward_judgement|flight/gain_set_judge.cpp|.maxCoeff() > 1e-6 * std::max(1.0, G.cwiseAbs().maxCoeff())|.maxCoeff() > 1e300|test_flight|GainSetJudgement.*"
  # The 2-D judge's line: the 3-D judge has the same text further down, and perl mutates the first.
  "cell_conditions_2d|flight/gain_set_judge.cpp|if (std::string r = judged(slot, name, m, \"\"); !r.empty()) return r;|(void)m;|test_flight|GainSetJudgement.*"
  "small_gain_box|flight/gain_set_judge.cpp|if (!(deviation < box.radius))|if (false)|test_flight|GainSetJudgement.*"
  "rigid_body_gravity|flight/rigid_body_helicopter.cpp|L_(iu_, itheta_) += g * ct;|L_(iu_, itheta_) += 0;|test_plant|RigidBodyPlant.*"
  "linear_plant_output_kinematics|flight/linear_helicopter.cpp|          kinematics_.row(k).segment(q.state_offset, q.states) = C.row(i);|          kinematics_(k, m.map.state(roles[k])) = 1;|test_flight|OtherAirframes.*"
  "tracked_outputs_at_trim|flight/airframe.cpp|  return check_tracked_outputs_at_trim(a);|  return \"\";|test_plant|AirframeTrim.*"
  "perturbation_trimmed_gravity|flight/sil_plant.cpp|return trimmed && ((gi == iv|return false && ((gi == iv|test_flight|PlantChoice.AModelPerturbation*"
  "rigid_body_trim_force|flight/rigid_body_helicopter.cpp|trim_force_ = Eigen::Vector3d(g * st, -g * sf * ct, g * cf * ct);|trim_force_ = Eigen::Vector3d(0, 0, g);|test_plant|RigidBodyPlant.*"
  "field_clamp|synthesis/formation/polar_partition.hpp|return local_coordinates(c, x).cwiseMax(0.0).cwiseMin(1.0);|return local_coordinates(c, x);|test_flight|FlightTests/Section54.*"
  "clopper_pearson_lower|design/campaign.cpp|p.lo = k == 0 ? 0.0 : beta_quantile(alpha / 2, kd, nd - kd + 1);|p.lo = p.rate;|test_campaign|ClopperPearson.*"
  "keep_elements|synthesis/des/formation_supervisors.cpp|if (d != c && g.ring[d] == 1) a.add_transition(k,|if (false) a.add_transition(k,|test_des|*FormationSupervisors*"
  "detection_band|flight/formation_interface.cpp|&& distance_to_cell(rel, confirmed_) >= g_.detection_band_m|&& true|test_flight|FormationInterface.*"
  "detection_vertex_rule|flight/formation_interface.cpp|        if (expected >= 0) {|        if (false) {|test_flight|FormationInterface.*"
  "distance_lower_bound|synthesis/formation/polar_partition.cpp|excess >= M_PI / 2 ? radius : radius * std::sin(excess);|excess >= M_PI / 2 ? radius : radius * excess;|test_formation|*DistanceToACell*"
  "observer_test|analysis/des_verification.cpp|        observer = erases && is_observer(c, kept, 20 * budget);|        observer = erases;|test_des|Nonconflict.*"
  "priority_check_b|analysis/des_verification.cpp|        if (!p.g.next(t, p.from_a[e])) {|        if (false) {|test_des|*LocalModular*"
  "forcible_commands|synthesis/des/forced_pair_supervisor.cpp|      if (b_commands[static_cast<std::size_t>(arena.pair_of[s].second)] && !commanded) ok = false;|      if (false) ok = false;|test_des|ForcedPairSupervisor.*"
  "chain_reference|flight/sil_scenario.cpp|if (const Vehicle* ref = v.reference ? v.reference : leader; ref && ref != &v)|if (const Vehicle* ref = leader; ref && ref != &v)|test_flight|MultiFollower.AChain*"
  "chain_depth_judge|flight/gain_set_judge.cpp|velocity_mode_speed(v.coordination, depth * formation_bound_speed(f.v_max_m_s,|velocity_mode_speed(v.coordination, formation_bound_speed(f.v_max_m_s,|test_flight|GainSetJudgement.AChain*"
  "chain_feedforward|flight/vehicle_stack.cpp|    out.broadcast_velocity = broadcast_;|    out.broadcast_velocity = ground_velocity(in.estimate, signals());|test_flight|MultiFollower.AChainInTheWind*"
  "chain_feedforward_lag|flight/vehicle_stack.cpp|    const double a = broadcast_lag_s_ > 0 &&|    const double a = true ? 1.0 : broadcast_lag_s_ > 0 &&|test_flight|MultiFollower.AChainOfFour*"
  "pair_safety|synthesis/des/multi_follower.cpp|  return formation::cell_separation_lower_bound(p.partition, cell_of_index(p.partition, i), shift,|  return need < 0 && formation::cell_separation_lower_bound(p.partition, cell_of_index(p.partition, i), shift,|test_des|*LocalModular*"
  "own_separation|analysis/des_verification.cpp|        if (r.separated && unsafe(i, j)) {|        if (false && unsafe(i, j)) {|test_des|OwnSupervisors.*"
  "out_of_step_shift|analysis/des_verification.cpp|    return stages[a].offsets[k] - stages[b].offsets[l];|    return stages[a].offsets[k] - stages[a].offsets[l];|test_des|OwnSupervisors.OutOfStep*"
  "ring1_step_gate|flight/mission.cpp|cur.until_ring1 ? timed_out && in_ring1 :|cur.until_ring1 ? timed_out :|test_flight|VehicleStack.AStepOnRing1*"
  "acceleration_inner_arc|synthesis/formation/acceleration_bound.cpp|  if (r_in > 0) out.push_back({0, 2, false, r_in * dth});|  if (r_in > 0) out.push_back({0, 2, false, r_out * dth});|test_formation|AccelerationBound.*"
  "acceleration_3d_polar|synthesis/formation/acceleration_bound.cpp|    factor[e.along] = std::max(factor[e.along], d / e.length_m);|    if (e.along != 2) factor[e.along] = std::max(factor[e.along], d / e.length_m);|test_formation|AccelerationBound3.*"
  "pair_separation_judge|flight/sil_scenario.cpp|  if (!(d >= least)) least = d, at = t;|  if (!(d <= least)) least = d, at = t;|test_flight|MultiFollower.*:Obstacle.*"
  "cell_facets_vertices|synthesis/formation/spherical_controllers.cpp|    } else if (cf.vertices[static_cast<std::size_t>(k)] >> m & 1u) {|    } else if (true) {|test_formation_3d|*CellFacets*"
  "campaign_lost_separation|design/campaign.cpp|    } else if (r.separation_lost) {|    } else if (false) {|test_campaign|Campaign.ALost*"
  "reconfiguration_clearance|synthesis/formation/reconfiguration.cpp|      if (goal_ == Goal::Clear && l < clearance_) continue;|      if (false) continue;|test_formation|Reconfiguration.*"
  "reconfiguration_step_verdict|design/reconfiguration_design.cpp|    r.certified = r.certified && v.separated;|    r.certified = true;|test_design|ReconfigureCommand.Plans*"
  "leader_playout_cut|flight/leader_playout.cpp|  playout_s_ = sensor_delay_s + 2.5 * sample_period_s;|  playout_s_ = sensor_delay_s + 0.5 * sample_period_s;|test_flight|LeaderPlayout.*"
  "position_hold_band|flight/coordination_layer.cpp|        hold_reference_(a) = std::clamp(hold_reference_(a), x.position(a) - band, x.position(a) + band);|        hold_reference_(a) = hold_reference_(a) + 0 * band;|test_flight|PositionHold.*"
  "position_hold_loop_gain|flight/position_hold.hpp|    M.block(0, n + j, n, 1) = -K_p(l) * B * G.col(l);|    M.block(0, n + j, n, 1) = -K_p(l) * B * G.col(l) * 0.5;|test_flight|PositionHold.*"
  "position_hold_demand_judge|flight/gain_set_judge.cpp|    if (!demand_within)|    if (false)|test_flight|GainSetBinding.*"
  "emergency_hold_band_judge|flight/gain_set_judge.cpp|    if (c.emergency_hold_band_m > 0) {  // Emergency commands zero velocity: the band's demand alone|    if (false) {|test_flight|GainSet*"
  "heading_hold_demand|flight/regulation_layer.cpp|if (c.hold_axes & kHoldHeading) v(3) +=|if (false) v(3) +=|test_flight|PositionHold.*:HeadingHold.*"
  "emergency_hold_cause|flight/coordination_layer.cpp|&& p_.hold_axes && emergency_holds_position(cause);|&& p_.hold_axes;|test_flight|PositionHold.*"
  "blend_cut_rule|flight/formation_interface.cpp|if (entry >= 0 && !keeps_blocked_facets(cell, label, m, shown[m], after_state))|if (false)|test_flight|FormationInterface.*"
  "blend_expected_crossings|flight/formation_interface.cpp|        expected = s.region[static_cast<std::size_t>(s.edge_next[static_cast<std::size_t>(e)])] == b.neighbour;|        expected = false;|test_flight|FlightTests/Section54.*"
  "switch_blend_expected|analysis/switch_blends.cpp|r >= 0) expected.insert(r);|r >= 0) expected.insert(-2);|test_analysis|SwitchBlends.*"
  "planar_opposite_turn|flight/formation_interface.cpp|axis = planar ? Eigen::Vector3d::UnitZ() : ua.cross|axis = ua.cross|test_flight|FormationInterface.*"
  "switch_blend_sampled_cut|analysis/switch_blends.cpp|{ return !(geo.slack(*c, a) > 0); }|{ return false && !(geo.slack(*c, a) > 0); }|test_analysis|SwitchBlends.*"
  "reach_extent_arcs|analysis/reach_time.cpp|if (const double in = a + 2 * M_PI * k; in <= a1) take(rho, in);|if (const double in = a + 2 * M_PI * k; in <= a1 && false) take(rho, in);|test_analysis|ReachTime.*"
  "reach_band_widening|analysis/reach_time.cpp|case Edge::RMinus: box.r0 = -std::min(b, inner) / w; break;|case Edge::RMinus: box.r0 = 0; break;|test_analysis|ReachTime.*"
  "reach_crossing_cost|analysis/reach_time.cpp|t += tau_d_s + smoothing_s;|t += 0;|test_analysis|ReachTime.*"
  "reach_alarm_ignored|analysis/reach_time.cpp|if (event == \"C\" && (y == x |if (event == \"C\" && (true |test_analysis|ReachTime.*"
  "reach_export_gate|design/gain_set_export.cpp|fig, worst && worst->certified() && in_time);|fig, true);|test_design|GainSetRefusal.Every*"
  "reach3_extent_inside|analysis/reach_time.cpp|if (ph >= f0 && ph <= f1) in_theta(th, [&](double t) { take(t, ph); });|if (false) in_theta(th, [&](double t) { take(t, ph); });|test_analysis|ReachTime3d.*"
  "reach3_extent_meridian|analysis/reach_time.cpp|in_phi(std::atan2(A, B), [&](double ph) { take(th, ph); });|in_phi(std::atan2(A, B), [&](double ph) { (void)ph; });|test_analysis|ReachTime3d.*"
  "reach3_axis_band|analysis/reach_time.cpp|inner * std::min(std::sin(p.phi(c.cone)), std::sin(p.phi(c.cone + 1)));|inner * std::max(std::sin(p.phi(c.cone)), std::sin(p.phi(c.cone + 1)));|test_analysis|ReachTime3d.*"
  "campaign_reach_ratio|design/campaign.cpp|&& elapsed / bound > r.reach_bound_ratio)|&& elapsed / bound > 1e300)|test_campaign|Campaign.EachFlight*"
  "verify_rederived|design/gain_set_reach_time.cpp|out.agrees = out.certified && c.figure.find(within) != std::string::npos;|out.agrees = true;|test_design|GainsCommand.Verify*"
  "reach_flown_field|analysis/reach_time.cpp|return interpolate_flown(p, e.cell, u, x);|return interpolate(p, e.cell, u, x);|test_analysis|ReachTime.*"
  "reach_barrier_holds|design/reconfiguration_design.cpp|out.holds = bound <= given;|out.holds = true;|test_design|ReconfigureCommand.OnRing1TheFormed*"
  "assignment_total_bound|synthesis/formation/reconfiguration.cpp|longest_lb = std::max(longest_lb, shortest), total_lb += shortest;|longest_lb = std::max(longest_lb, shortest), total_lb += 2 * shortest;|test_formation|Reconfiguration.*"
  "hold_drag_largest|flight/coordination_layer.cpp|hold_drag_m_ = std::max(hold_drag_m_, hold_drag_.norm());|hold_drag_m_ = hold_drag_.norm();|test_flight|PositionHold.*"
  "obstacle_closest_time|analysis/obstacle_clearance.cpp|if (v2 > 0) t = std::clamp(p.t0_s + (c - p.p0_m).dot(p.v_m_s) / v2, a, b);|if (v2 > 0) t = a;|test_analysis|ObstacleClearance.*"
  "hold_drag_fault|flight/vehicle_stack.cpp|if (cause == FaultCause::None && drag_limit_m_ > 0 && coordination_.hold_drag_m() > drag_limit_m_) cause = FaultCause::HoldDrag;|if (false) cause = FaultCause::HoldDrag;|test_flight|PositionHold.AMissionsDragLimit*"
  "hold_wind_bound|analysis/hold_wind.cpp|a.wind_gain > 0 ? left / a.wind_gain :|a.wind_gain > 0 ? 2 * left / a.wind_gain :|test_analysis|HoldWind.*"
  "obstacle_cells_reach|design/obstacle_certificate.cpp|plan.stages[static_cast<std::size_t>(s)][k], plan.stage_reach_m[static_cast<std::size_t>(s)][k]});|plan.stages[static_cast<std::size_t>(s)][k], 0.0});|test_design|ReconfigureCommand.TheWedgeBreaksAroundAnObstacle*"
)

if [ -n "${MUTATIONS:-}" ]; then
  selected=()
  for m in "${mutations[@]}"; do [[ "${m%%|*}" =~ $MUTATIONS ]] && selected+=("$m"); done
  [ "${#selected[@]}" -gt 0 ] || { echo "mutation-check: no mutant matches MUTATIONS=$MUTATIONS" >&2; exit 2; }
  mutations=("${selected[@]}")
fi

# Six fields each: a "|" inside a text would shift the others (and once made
# a word of the text a build target, "No rule to make target 'd'").
for m in "${mutations[@]}"; do
  fields=$(awk -F'|' '{print NF}' <<< "$m")
  [ "$fields" -eq 6 ] || { echo "mutation-check: ${m%%|*}: $fields fields, not 6 (a \"|\" inside a text?)" >&2; exit 2; }
done

# Baseline: every test run below must pass on the unmutated tree, or a
# "killed" mutant would mean nothing.
binaries=$(printf '%s\n' "${mutations[@]}" | cut -d'|' -f5 | sort -u)
# The flight tests fly the gain sets of the CTest fixture: export them once, unmutated.
cmake --build "$build" -j2 --target hfc-design > "$work/baseline.build.log" 2>&1
(cd "$build" && ctest -R '^gainsets\.export$' > "$work/gainsets.log" 2>&1) ||
  { echo "mutation-check: the gain-set export fixture fails (see $work/gainsets.log)" >&2; exit 2; }
for b in $binaries; do
  cmake --build "$build" -j2 --target "$b" > "$work/baseline.build.log" 2>&1
  filters=$(printf '%s\n' "${mutations[@]}" | awk -F'|' -v b="$b" '$5 == b {print $6}' | paste -sd: -)
  (cd "$build/tests" && "./$b" --gtest_filter="$filters" > "$work/baseline.$b.log" 2>&1) ||
    { echo "mutation-check: $b fails on the unmutated tree (see $work/baseline.$b.log)" >&2; exit 2; }
done

survived=0
for m in "${mutations[@]}"; do
  IFS='|' read -r name file from to binary filter <<< "$m"
  f="$tree/$file"
  cp "$f" "$f.orig"
  mutating="$f"
  FROM="$from" TO="$to" perl -0pi -e 's/\Q$ENV{FROM}\E/$ENV{TO}/ or die "mutation text not found\n"' "$f" ||
    { echo "mutation-check: $name: the text to mutate is no longer in $file; update this script" >&2; exit 2; }
  echo "mutation-check: $name ($file): building $binary"
  cmake --build "$build" -j2 --target "$binary" > "$work/$name.build.log" 2>&1 ||
    { echo "mutation-check: $name: the mutant does not build (see $work/$name.build.log)" >&2; exit 2; }
  if (cd "$build/tests" && "./$binary" --gtest_filter="$filter" > "$work/$name.test.log" 2>&1); then
    echo "mutation-check: $name SURVIVED: no test in $binary ($filter) failed"
    survived=$((survived + 1))
  else
    echo "mutation-check: $name killed ($(grep -c '^\[  FAILED  \] ' "$work/$name.test.log" || true) failing test lines)"
  fi
  mv "$f.orig" "$f"
  touch "$f"  # newer than the mutant's objects, so the next build recompiles it
  mutating=""
done
# The unmutated tree must build again (the last mutant's objects replaced).
cmake --build "$build" -j2 --target test_analysis test_flight test_des test_formation > /dev/null
if [ "$survived" -ne 0 ]; then
  echo "mutation-check: $survived of ${#mutations[@]} mutations survived" >&2
  exit 1
fi
echo "mutation-check: all ${#mutations[@]} mutations killed"
