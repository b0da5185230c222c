// yawdamper design report (Typst).  Every string from an input file arrives as data
// (json("data.json")) and is shown with #value, never parsed as markup.
#let data = json("data.json")
#let designs = data.designs
#let nd = calc.max(designs.len(), 1)
#set document(title: "Yaw damper design report")
#set page(paper: "a4", flipped: true, margin: (x: 1.1cm, y: 1.2cm),
  footer: context [#set text(size: 7pt); yawdamper #data.versions.yawdamper design-report #h(1fr) #counter(page).display("1 / 1", both: true)])
#set text(size: 7.5pt)
#set table(inset: 2.5pt, stroke: 0.4pt + luma(160))
#show heading.where(level: 1): it => { pagebreak(weak: true); block(below: 0.6em, text(size: 13pt, it)) }
#show heading.where(level: 2): set text(size: 9pt)

#let lvfill(l) = if l == 1 { rgb("#c8f0c8") } else if l == 2 { rgb("#fff2a8") } else if l == 3 { rgb("#ffc98a") } else if l == 4 { rgb("#f4a0a0") } else { none }
#let stfill(s) = if s == "pass" { rgb("#c8f0c8") } else if s == "fail" { rgb("#f4a0a0") } else { luma(228) }
#let sttext(s) = if s == "pass" { [*PASS*] } else if s == "fail" { [*FAIL*] } else { [_N/A_] }
#let val(x) = if x == none { [--] } else { [#x] }
#let crit-of-mode = (dutch_roll: ("dutch_roll_zeta", "dutch_roll_zeta_omega", "dutch_roll_omega"), roll: ("roll_tau",), spiral: ("spiral_T2",))
#let mode-level(hq, name) = {
  if hq == none { return none }
  let names = crit-of-mode.at(name, default: ())
  let lv = hq.filter(c => c.name in names and type(c.level) == int).map(c => c.level)
  if lv.len() == 0 { none } else { calc.max(..lv) }
}
#let modetable(rows, hq) = table(columns: 7, align: (left,) + (right,) * 6,
  table.header([*mode*], [*eigenvalue*], [*ω#sub[n]*], [*ζ*], [*T*], [*T#sub[2]*], [*T#sub[1/2]*]),
  ..rows.map(m => {
    let f = lvfill(mode-level(hq, m.name))
    (m.name, m.eigenvalue, m.omega_n, m.zeta, m.time_constant, m.time_to_double, m.time_to_half)
      .map(x => table.cell(fill: f, val(x)))
  }).flatten())
#let hqtable(rows) = table(columns: 6, align: (left,) + (right,) * 5,
  table.header([*criterion*], [*value*], [*level*], [*required*], [*margin*], []),
  ..rows.map(c => {
    let f = lvfill(c.level)
    (c.name, c.value, c.level, c.threshold, c.margin).map(x => table.cell(fill: f, val(x))) + (table.cell(fill: stfill(if c.passed { "pass" } else { "fail" }), sttext(if c.passed { "pass" } else { "fail" })),)
  }).flatten())
#let figs(d, key) = {
  for f in data.figures.filter(f => f.design == d.name and f.section == key) {
    figure(image(f.file, width: 100%), caption: [#strong(f.title). #f.caption], supplement: none, numbering: none)
  }
}
#let na(sec) = block(fill: luma(235), inset: 4pt, width: 100%, emph[#sec.title: not available (#sec.reason)])
#let kv(pairs) = table(columns: 2, align: (left, right), stroke: none, ..pairs.map(p => (p.at(0), val(p.at(1)))).flatten())

#let section-body(key, d, s) = {
  if key == "formulation" {
    [Used: *#s.used*.]
    table(columns: 4, align: (left, right, left, left),
      table.header([*formulation*], [*largest real root*], [*spiral*], [*heading*]),
      ..s.models.pairs().map(((form, m)) => (
        [#form #if form == s.used [(used)]], val(m.largest_real_root),
        m.modes.filter(r => r.name == "spiral").map(r => r.eigenvalue).join(", ", default: "--"),
        m.modes.filter(r => r.name == "heading").map(r => r.eigenvalue).join(", ", default: "--"))).flatten())
  } else if key == "modes" {
    text(size: 7pt)[At fill #s.point.fill, dihedral #s.point.dihedral_deg deg; gain #s.damper_gain_cr2144 s, washout #s.washout 1/s.]
    parbreak()
    [*Open loop*]
    modetable(s.open_loop, s.at("open_loop_hq", default: none))
    [*Closed loop*]
    modetable(s.closed_loop, s.at("closed_loop_hq", default: none))
    if "closed_loop_hq" in s { [*Handling qualities, closed loop*]; hqtable(s.closed_loop_hq) }
    if "hq_note" in s { emph(s.hq_note) }
  } else {
    if "summary" in s { kv(s.summary) }
    for t in s.at("tables", default: ()) {
      [*#t.title*]
      if t.rows.len() == 0 { emph[none] } else {
        table(columns: t.columns.len(), align: right, table.header(..t.columns.map(c => strong(c))),
          ..t.rows.flatten().map(val))
      }
    }
    for n in s.at("notes", default: ()) { text(size: 7pt, emph(n)) }
    figs(d, key)
  }
}

#align(center, text(size: 16pt, weight: "bold")[Yaw damper design report])
#align(center)[Plant: *#data.plant.data.name* \ Designs: #designs.map(d => d.name).join(", ") \
  #if data.options.quick [Quick run (coarse grids).] else [Full run.] Created #data.created in #data.elapsed_s s.]

== Summary
#table(columns: 7, align: left,
  table.header([*design*], [*formulation*], [*gain (CR-2144) [s]*], [*washout [1/s]*], [*outcome*], [*failing criteria*], [*expected*]),
  ..designs.map(d => (d.name, d.formulation, val(d.damper.gain_cr2144), val(d.damper.washout),
    table.cell(fill: stfill(if d.outcome.passed { "pass" } else { "fail" }), sttext(if d.outcome.passed { "pass" } else { "fail" })),
    d.outcome.failures.join(", ", default: "--"),
    [#d.expected.outcome #if d.expected.failures.len() > 0 [(#d.expected.failures.join(", "))] #if not d.outcome.as_expected [-- differs]])).flatten())
#for d in designs.filter(d => d.description != "") [ *#d.name*: #d.description \ ]

== Plant
#let p = data.plant.data
#grid(columns: (1fr, 2fr), gutter: 1em,
  kv((("airspeed [m/s]", p.flight.airspeed_m_s), ("dynamic pressure [Pa]", p.flight.dynamic_pressure_Pa),
      ("Mach", p.flight.mach), ("alpha [deg]", p.flight.alpha_deg), ("flight path [deg]", p.flight.flight_path_deg),
      ("theta0 [deg]", p.flight.theta0_deg), ("mass [kg]", p.mass.mass_kg), ("Ix [kg m²]", p.mass.Ix_kg_m2),
      ("Iz [kg m²]", p.mass.Iz_kg_m2), ("Ixz [kg m²]", p.mass.Ixz_kg_m2), ("S [m²]", p.geometry.S_m2), ("b [m]", p.geometry.b_m))),
  table(columns: 9, align: (left, left) + (right,) * 7,
    table.header([*tank*], [*placement*], [*fill*], [*length [m]*], [*depth [m]*], [*fuel [kg]*], [*sweep [deg]*], [*dihedral [deg]*], [*ζ*]),
    ..p.tanks.map(t => (t.name, t.placement, t.fill, t.length_m, t.depth_m, t.fuel_mass_kg, t.sweep_deg, t.dihedral_deg, t.damping).map(val)).flatten()))
=== Data sources
#text(size: 6pt, table(columns: (auto, auto, auto, 1fr, auto), align: (left, right, left, left, left),
  table.header([*key*], [*value*], [*unit*], [*source*], [*basis*]),
  ..p.sources.map(s => (s.key, s.value, s.unit, s.source, s.basis).map(val)).flatten()))

#for (key, title) in data.section_order [
  = #title
  #if key == "formulation" and designs.len() > 0 and designs.at(0).sections.at("formulation", default: (status: "")).status == "ok" [
    #text(size: 7pt, designs.at(0).sections.formulation.data.note)
  ]
  #grid(columns: (1fr,) * nd, gutter: 0.8em,
    ..designs.map(d => {
      block(fill: rgb("#446"), inset: 3pt, width: 100%, text(fill: white, weight: "bold", d.name))
      let sec = d.sections.at(key, default: none)
      if sec == none { emph[not computed in this run] }
      else if sec.status != "ok" { na(sec) }
      else { section-body(key, d, sec.data) }
    }))
]

= Comparison: pass / fail per criterion, worst point of the envelope
#table(columns: (auto,) + (1fr,) * nd, align: left,
  table.header([*criterion*], ..designs.map(d => strong(d.name))),
  ..data.criteria.map(cname => (cname,) + designs.map(d => {
    let found = d.criteria.filter(c => c.name == cname)
    if found.len() == 0 { table.cell(fill: luma(228), emph[not required]) } else {
      let c = found.at(0)
      table.cell(fill: stfill(c.status))[#sttext(c.status)#if c.value != none [; worst #c.value #if c.threshold != none [(req. #c.threshold)]]#if c.worst_point.len() > 0 [ at #c.worst_point.pairs().map(((k, v)) => k + " " + v).join(", ")]#if c.message != "" [ \ #text(size: 6.5pt, c.message)]#if not c.required [ \ #text(size: 6.5pt, emph[shown only: not required by this design])]]
    }
  })).flatten())

#text(size: 6.5pt)[Software: #data.versions.pairs().map(((k, v)) => k + " " + v).join("; "). Every number shown here is in results.json.]
