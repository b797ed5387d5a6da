#include "systems/plan.hpp"

#include <cmath>
#include <sstream>

#include "systems/affine_shear.hpp"
#include "systems/contact_force.hpp"
#include "systems/contact_pipeline.hpp"
#include "systems/force_accumulate.hpp"
#include "systems/integrate.hpp"
#include "systems/neighbor_rebuild.hpp"
#include "systems/stress.hpp"
#include "systems/tangential_force.hpp"

namespace av::sys {

Effects effects_of(const SceneConfig& s) {
  Effects e;
  const bool all = s.effects.force_all;
  e.friction = all || s.contact.mu > 0.0;
  e.rotation = e.friction;
  e.shear = all || s.shear.strain_step > 0.0;
  e.avalanches = s.analysis.avalanches && e.shear;
  e.spectrum = s.analysis.spectrum && e.shear;
  e.series = s.output.series_every > 0;
  e.snapshots = true; // at least the final one
  e.stress_every_step = all || e.avalanches || e.spectrum;
  e.capture = e.avalanches && s.analysis.capture_min_size > 0;
  return e;
}

namespace {
using D = Data;
} // namespace

Plan make_plan(const SceneConfig& scene, const Derived& d, RunFile* out) {
  Plan plan;
  plan.effects = effects_of(scene);
  const ContactModel model = contact_model(scene);
  plan.law = model.describe();
  plan.masses = scene.particles.mass;
  const Effects& e = plan.effects;
  plan.state = std::make_shared<PlanState>();
  PlanState* st = plan.state.get();
  auto& v = plan.systems;

  // Geometry, history, normal force and, under the standard law, the whole tangential law in one
  // vectorized pass (contact_force, equal to contact_update + normal_force + tangential_force,
  // operation for operation), which also leaves the stress sums when stress runs every step. A
  // convention that needs the separate projection keeps tangential_force as its own system (which
  // advances the history itself under need_history_in_projection), and the stress system sums
  // the stored slots.
  const ContactSteps steps = contact_steps(model, e.friction);
  const kern::TangentialMode mode = steps.force.tangential;
  // Forces final in the pass: it also leaves the stress sums (when stress runs every step) and
  // each slot's force record, which the gather then reads instead of five slot columns.
  const bool final_forces =
      mode == kern::TangentialMode::none || mode == kern::TangentialMode::capped;
  const bool fused_stress = e.stress_every_step && final_forces;
  // The sheared sweep also writes the contact pass's particle records (with the spins' part for
  // the modes that read it), which the pass reuses unless a rebuild re-sorted the particles.
  const IntegrateParams ip{
      .rotation = e.rotation, .records = true, .record_spins = mode != kern::TangentialMode::none};
  ContactForceParams cf = steps.force;
  cf.stress = fused_stress ? &st->stress_partials : nullptr;
  cf.pair_forces = final_forces;
  const TangentialForceParams fp = steps.tangential;
  // The force gather and the second half kick in one sweep over the particles.
  // With stress every step it also leaves each block's kinetic energy lanes for the stress system.
  const ForceAccumulateParams fa{.frictional = e.friction,
                                 .kick = true,
                                 .rotation = e.rotation,
                                 .pair_forces = final_forces,
                                 .kinetic = e.stress_every_step ? &st->kinetic : nullptr};
  const StressParams sp{.frictional = e.friction,
                        .partials = fused_stress ? &st->stress_partials : nullptr,
                        .kinetic = e.stress_every_step ? &st->kinetic : nullptr};

  // Each system's reads and writes are declared next to its function (<system>_access).
  auto entry = [](std::string name, Access a, std::function<void(World&)> run,
                  std::function<bool(const World&)> when, std::string note) {
    return SystemEntry{std::move(name), a.reads,         a.writes,
                       std::move(run),  std::move(when), std::move(note)};
  };
  if (e.shear) // one sweep: the half kick, the drift, the affine step and the rebuild measure
    v.push_back(entry(
        "kick_drift_shear", kick_drift_shear_access(ip),
        [ip, st](World& w) {
          st->displacement2 = kick_drift_shear(ip, w);
          st->records_rebuilds = w.neighbor.rebuilds;
        },
        {},
        "velocity Verlet half kick + drift, x += dgamma y, LE offset += dgamma L, displacement "
        "since the rebuild, the contact pass's particle records: one sweep"));
  else
    v.push_back(entry(
        "integrate_first_half", integrate_first_half_access(ip),
        [ip](World& w) { integrate_first_half(ip, w); }, {}, "velocity Verlet: half kick + drift"));
  // The sweep's displacement measure is used once; without it (a system run alone) it is
  // measured here.
  v.push_back(entry(
      "neighbor_rebuild", neighbor_update_access(),
      [st](World& w) {
        const double m = st->displacement2;
        st->displacement2 = -1.0;
        if (m >= 0)
          neighbor_update(w, m);
        else
          neighbor_update(w);
      },
      {}, "when a pair may have closed the skin; re-sorts particles in cell order"));
  v.push_back(entry(
      "contact_force", contact_force_access(cf),
      [cf, st](World& w) {
        ContactForceParams p = cf;
        p.records_filled = st->records_rebuilds == w.neighbor.rebuilds;
        st->records_rebuilds = -1;
        contact_force(p, w);
      },
      {},
      steps.force_note + (fused_stress ? " + stress sums" : "") +
          (final_forces ? " + per-slot force records" : "") + ", one SIMD pass"));
  if (steps.projection)
    v.push_back(entry(
        "tangential_force", tangential_force_access(fp),
        [fp](World& w) { tangential_force(fp, w); }, {}, steps.projection_note));
  v.push_back(entry(
      "force_accumulate", force_accumulate_access(fa), [fa](World& w) { force_accumulate(fa, w); },
      {},
      std::string("per-particle gather") + (final_forces ? " of the force records" : "") +
          " + velocity Verlet second half kick" +
          (e.stress_every_step ? " + kinetic energy lanes" : "") + ", one sweep"));
  v.push_back({"advance_clock",
               bits(D::box),
               bits(D::box),
               [](World& w) {
                 ++w.box.step;
                 w.box.time = w.time_at(w.box.step); // the clock's product, not a sum
               },
               {},
               "step, time"});

  v.push_back(entry(
      "health_check", health_check_access(),
      [st](World& w) { health_check(HealthParams{}, w, st->last_good); },
      [](const World& w) { return w.box.step % health_every == 0; },
      "every " + std::to_string(health_every) + " steps: blow-up detection"));

  const std::int64_t every = scene.output.series_every;
  const double snap_every = scene.output.snapshot_every;
  st->next_snapshot_strain = snap_every > 0 ? snap_every : std::numeric_limits<double>::infinity();
  auto output_step = [every](const World& w) { return every > 0 && w.box.step % every == 0; };
  auto snapshot_step = [st](const World& w) { return w.box.strain >= st->next_snapshot_strain; };
  std::function<bool(const World&)> stress_when;
  if (!e.stress_every_step)
    stress_when = [output_step, snapshot_step](const World& w) {
      return output_step(w) || snapshot_step(w);
    };
  v.push_back(entry(
      "stress", stress_access(sp), [sp](World& w) { stress(sp, w); }, stress_when,
      e.stress_every_step ? "every step" : "at output steps"));
  if (e.avalanches) {
    st->trackers =
        std::make_unique<AvalancheTrackers>(d.box_length * d.box_length, scene.shear.strain_step,
                                            scene.shear.dt, scene.shear.steady_from);
    v.push_back(entry(
        "avalanche_tracker", track_avalanches_access(),
        [st](World& w) { track_avalanches(*st->trackers, w); }, {},
        "sigma, sigma_n, sigma_t every step"));
  }
  if (e.capture) {
    const auto& a = scene.analysis;
    st->capture = std::make_unique<CaptureState>(
        CaptureParams{.min_size = a.capture_min_size,
                      .events_per_strain = a.capture_events_per_strain,
                      .bytes_per_strain = a.capture_mib_per_strain * 1024.0 * 1024.0,
                      .steady_from = scene.shear.steady_from});
    // Contacts per frame for the estimate: z / 2 per disk, z = 4.87 (mu = 0) and 4.62 (mu =
    // 0.1) measured in the steady state at N = 8192 (campaigns/paper-8192/results), so 2.5 N;
    // the slid pairs counted as if every contact slid (an upper bound).
    const double per_event = event_bytes_estimate(scene.particles.n, 2.5 * scene.particles.n);
    std::ostringstream note;
    note.precision(3);
    note << "S >= " << a.capture_min_size << ": start and end frames, ~"
         << per_event / (1024.0 * 1024.0) << " MiB raw per event (80 N bytes of disks + 64 "
         << "bytes per contact: both frames and the slid pairs, taking 2.5 N contacts); a copy of "
            "the previous step every step "
         << "in the steady state (" << 40 * scene.particles.n << " bytes of disks + 9 bytes per "
         << "pair slot); caps " << a.capture_events_per_strain << " events and "
         << a.capture_mib_per_strain << " MiB per strain (0 = none)";
    v.push_back(entry(
        "event_capture", capture_events_access(),
        [st](World& w) { capture_events(*st->capture, st->trackers->total, w); }, {}, note.str()));
  }
  if (e.spectrum) {
    const auto seg = static_cast<std::size_t>(scene.analysis.spectrum_segment);
    st->spectrum = std::make_unique<SpectrumState>(seg + seg % 2, scene.shear.dt);
    const double from = scene.shear.steady_from;
    v.push_back({"spectrum",
                 D::observables | D::box,
                 bits(D::spectrum),
                 [st, from](World& w) { accumulate_spectrum(*st->spectrum, from, w); },
                 {},
                 "Welch segments of " + std::to_string(seg) + " steps, steady state"});
  }
  if (out) {
    if (e.series)
      v.push_back({"series_output", D::observables | D::box, bits(D::run_file),
                   [out](World& w) { out->append_series(w.box, w.obs); }, output_step,
                   "every " + std::to_string(every) + " steps"});
    if (e.avalanches) {
      out->set_avalanche_info(scene.shear.steady_from, scene.shear.strain_step, scene.shear.dt,
                              d.box_length);
      v.push_back({"avalanche_output", bits(D::avalanches), bits(D::run_file),
                   [st, out](World&) { flush_events(*st, *out); },
                   [st](const World&) {
                     return !st->trackers->total.pending().empty() ||
                            !st->trackers->normal.pending().empty() ||
                            !st->trackers->tangential.pending().empty();
                   },
                   "when events complete"});
    }
    if (e.capture)
      v.push_back({"event_output", bits(D::events) | D::static_props, bits(D::run_file),
                   [st, out](World& w) {
                     for (const CapturedEvent& ev : st->capture->ready)
                       out->write_event(ev, w);
                     st->capture->ready.clear();
                   },
                   [st](const World&) { return !st->capture->ready.empty(); },
                   "when a captured event ends: /events/<k>, one burst"});
    if (snap_every > 0)
      v.push_back({"snapshot_output",
                   D::positions | D::velocities | D::spins | D::static_props | D::box | D::pairs |
                       D::geometry | D::normal_force | D::tangential_force,
                   bits(D::run_file),
                   [st, out, snap_every](World& w) {
                     out->write_snapshot(w);
                     while (st->next_snapshot_strain <= w.box.strain)
                       st->next_snapshot_strain += snap_every;
                   },
                   snapshot_step, "every " + std::to_string(snap_every) + " strain"});
  }
  return plan;
}

std::string describe_plan(const Plan& plan) {
  std::ostringstream os;
  const Effects& e = plan.effects;
  os << "effects: friction=" << e.friction << " rotation=" << e.rotation << " shear=" << e.shear
     << " avalanches=" << e.avalanches << " spectrum=" << e.spectrum << " series=" << e.series
     << (e.capture ? " capture=1" : "") << "\n";
  os << "law: "
     << (e.friction               ? plan.law
         : plan.law == "standard" ? std::string("frictionless (mu = 0)")
                                  : plan.law + ", frictionless (mu = 0)")
     << "; masses: " << plan.masses << "\n";
  int k = 1;
  for (const SystemEntry& s : plan.systems) {
    os << k++ << ". " << s.name << "  [" << s.note << "]\n"
       << "     reads:  " << describe(s.reads) << "\n"
       << "     writes: " << describe(s.writes) << "\n";
  }
  return os.str();
}

void set_shear_rate(const SceneConfig& scene, World& w) {
  const std::int64_t fast = transient_steps(scene);
  const bool in_fast = w.box.step < fast;
  w.strain_step = in_fast ? scene.shear.transient_strain_step : scene.shear.strain_step;
  w.box.shear_rate = w.strain_step / w.dt;
  if (w.box.strain == strain_at_step(scene, w.box.step)) {
    // On the scene's own clock (a fresh run, or a restart of one): its origin, so every run of
    // the scene reaches the same strain at the same step, whatever it was cut into.
    w.step_origin = in_fast ? 0 : fast;
    w.strain_origin = strain_at_step(scene, w.step_origin);
    w.time_origin = static_cast<double>(w.step_origin) * w.dt;
  } else {
    // A world brought from elsewhere (another rate before, as the accuracy ladders do, or a
    // file whose strain was summed): the clock goes on from where the world is.
    w.step_origin = w.box.step;
    w.strain_origin = w.box.strain;
    w.time_origin = w.box.time;
  }
}

void prepare_shear(const SceneConfig& scene, World& w) {
  w.dt = scene.shear.dt;
  set_shear_rate(scene, w);
  // Cell-order re-sorting at rebuilds keeps neighbours close in memory (histories follow by
  // identity; snapshots are written in tag order).
  neighbor_configure(w, scene.neighbor.skin, ParticleOrder::cells);
  initial_forces(scene, w);
}

void initial_forces(const SceneConfig& scene, World& w) {
  const Effects e = effects_of(scene);
  neighbor_update(w);
  run_contact_steps(contact_steps(contact_model(scene), e.friction, false), w);
  force_accumulate({.frictional = e.friction}, w);
}

void flush_events(PlanState& st, RunFile& out) {
  if (st.trackers) {
    out.append_avalanches(Observable::total, st.trackers->total.take());
    out.append_avalanches(Observable::normal, st.trackers->normal.take());
    out.append_avalanches(Observable::tangential, st.trackers->tangential.take());
  }
}

void flush_online(PlanState& st, RunFile& out) {
  flush_events(st, out);
  if (st.spectrum && st.spectrum->accumulator.segments() > 0) {
    const SpectrumAccumulator& a = st.spectrum->accumulator;
    out.write_spectrum(a.omega(), a.power(), static_cast<std::int64_t>(a.segments()),
                       static_cast<std::int64_t>(a.segment_length()), a.sample_dt());
  }
}

void accumulate_spectrum(SpectrumState& s, double steady_from, const World& w) {
  if (w.box.strain <= steady_from)
    return;
  if (s.have_prev)
    s.accumulator.push(-(w.obs.sigma - s.prev_sigma) / w.dt);
  s.prev_sigma = w.obs.sigma;
  s.have_prev = true;
}

} // namespace av::sys
