// A scripted person at the teaching page who drives by sight with an analogue game
// controller: they keep a line LINE_MM off the right-hand wall as the map shows it, steering
// towards the point of that line a look-ahead in front of the robot (pure pursuit), and they
// see the map REACTION_MS late. In the teleoperation lap they drive throughout; afterwards
// they take over when the robot is clearly off their line (or a wall is close ahead) and let
// go once it is back on it. Nothing here knows the sensors' range: that is the point.
//
// It reads only what the page shows (`window.coherence`: the latest tick, the arena's walls
// from the session's `hello`) and acts only through `navigator.getGamepads`, as a real
// controller would. What it did is in `window.person`.
(() => {
  const LINE_MM = 22;          // body edge to the wall, as the person of issue 19 kept
  const TAKE_OVER_MM = 15;     // off the line by more than this: take the stick
  const LET_GO_MM = 5;         // back within this (and heading along it): let go
  const REACTION_MS = 200;
  const LOOK_AHEAD_S = 0.9;
  const LOOK_MIN_MM = 30;
  const FRONT_MIN_MM = 40;     // a wall this close ahead of the body: take the stick
  // How fast the robot turns at full stick, rad/s, as a person learns by feel in the first
  // seconds (two wheels at ±20 units of 8 mm/s, 53 mm apart), and the time in which they
  // aim to take out a heading error (a few reaction times: faster overshoots).
  const FULL_TURN_RAD_S = 6.0;
  const STEER_S = 0.4;
  const CRUISE = 0.8;

  const seen = [];             // [ms, tick], oldest first
  const person = { holding: false, takeovers: 0, heldTicks: 0, ticks: 0, error_mm: null, laps: [] };
  window.person = person;

  const sub = (a, b) => [a[0] - b[0], a[1] - b[1]];
  const len = (v) => Math.hypot(v[0], v[1]);
  function closest(w, p) {
    const a = [w[0], w[1]], d = [w[2] - w[0], w[3] - w[1]];
    const l2 = d[0] * d[0] + d[1] * d[1];
    const t = l2 > 0 ? Math.max(0, Math.min(1, ((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / l2)) : 0;
    return [a[0] + t * d[0], a[1] + t * d[1]];
  }
  function nearest(walls, p) {
    let best = null;
    for (const w of walls) {
      const q = closest(w, p);
      if (!best || len(sub(q, p)) < len(sub(best, p))) best = q;
    }
    return best;
  }
  // Distance along `dir` from `p` to the first wall, up to `max`.
  function free(walls, p, dir, max) {
    let best = max;
    for (const w of walls) {
      const e = [w[2] - w[0], w[3] - w[1]];
      const den = dir[0] * e[1] - dir[1] * e[0];
      if (Math.abs(den) < 1e-12) continue;
      const f = [w[0] - p[0], w[1] - p[1]];
      const t = (f[0] * e[1] - f[1] * e[0]) / den;
      const u = (f[0] * dir[1] - f[1] * dir[0]) / den;
      if (t >= 0 && u >= 0 && u <= 1) best = Math.min(best, t);
    }
    return best;
  }
  const wrap = (a) => Math.atan2(Math.sin(a), Math.cos(a));
  // The wall they follow is the arena's outer one, the first chain of the map's segments
  // (each starting where the one before ends); obstacles inside are only in the way.
  function outerWall(walls) {
    const chain = walls.slice(0, 1);
    for (const w of walls.slice(1)) {
      const p = chain[chain.length - 1];
      if (Math.hypot(w[0] - p[2], w[1] - p[3]) > 1e-6) break;
      chain.push(w);
    }
    return chain;
  }

  // The stick a person wants for the robot at `pose` moving at `speed` mm/s, and how far
  // off their line it is.
  function judge(walls, pose, speed, radius) {
    const pos = [pose[0], pose[1]], dir = [Math.cos(pose[2]), Math.sin(pose[2])];
    const ahead = Math.max(speed * LOOK_AHEAD_S, LOOK_MIN_MM);
    const room = free(walls, pos, dir, 2 * ahead);
    const reach = Math.min(ahead, 0.5 * room);
    const p = [pos[0] + reach * dir[0], pos[1] + reach * dir[1]];
    const q = nearest(walls, p);
    const away = sub(p, q), d = len(away);
    const n = d > 1e-9 ? [away[0] / d, away[1] / d] : [-dir[1], dir[0]];
    const along = [n[1], -n[0]];     // the wall kept on the right
    const target = [q[0] + n[0] * (radius + LINE_MM) + along[0] * (ahead - reach),
                    q[1] + n[1] * (radius + LINE_MM) + along[1] * (ahead - reach)];
    const to = sub(target, pos);
    const bearing = wrap(Math.atan2(to[1], to[0]) - pose[2]);
    const now = nearest(walls, pos);
    const error = len(sub(now, pos)) - radius - LINE_MM;
    const turn = Math.max(-1, Math.min(1, bearing / (FULL_TURN_RAD_S * STEER_S)));
    const frontGap = room - radius;
    return { turn, forward: Math.max(0.3, CRUISE - 0.4 * Math.abs(turn)), error, bearing, frontGap };
  }

  let axes = [0, 0, 0, 0];
  navigator.getGamepads = () => [{ id: "scripted by-sight person", index: 0, connected: true,
    mapping: "standard", timestamp: performance.now(), axes, buttons: [] }];

  setInterval(() => {
    const c = window.coherence, now = performance.now();
    const t = c.lastTick;
    if (t && (!seen.length || seen[seen.length - 1][1].tick !== t.tick)) {
      seen.push([now, t]);
      person.ticks++;
      if (t.teacher) person.heldTicks++;
    }
    // Keep the last two ticks shown at least REACTION_MS ago, and what came since.
    while (seen.length > 2 && seen[2][0] <= now - REACTION_MS) seen.shift();
    if (c.lastLap && person.laps[person.laps.length - 1] !== c.lastLap) person.laps.push(c.lastLap);
    const hello = c.hello;
    if (!hello || c.mode !== "running") { axes = [0, 0, 0, 0]; return; }
    if (seen.length < 2 || seen[1][0] > now - REACTION_MS) return;
    // What the person takes in now: the map as it was REACTION_MS ago.
    const [, prev] = seen[0], [, cur] = seen[1];
    const dt = Math.max(1, cur.tick - prev.tick) * hello.tick_s;
    const speed = len(sub(cur.pose, prev.pose)) / dt;
    // They judge where the robot is now, carrying the motion they saw on by their delay.
    const omega = wrap(cur.pose[2] - prev.pose[2]) / dt, lag = REACTION_MS / 1000;
    const h = cur.pose[2];
    const pose = [cur.pose[0] + speed * lag * Math.cos(h), cur.pose[1] + speed * lag * Math.sin(h), h + omega * lag];
    const j = judge(outerWall(hello.walls), pose, speed, hello.body_radius_mm);
    person.error_mm = j.error;
    const offLine = Math.abs(j.error) > TAKE_OVER_MM || j.frontGap < FRONT_MIN_MM;
    const backOn = Math.abs(j.error) < LET_GO_MM && Math.abs(j.bearing) < 0.2 && j.frontGap >= FRONT_MIN_MM;
    if (cur.lap === 0) {
      person.holding = true;
    } else if (!person.holding && offLine) {
      person.holding = true;
      person.takeovers++;
    } else if (person.holding && backOn) {
      person.holding = false;
    }
    axes = person.holding ? [-j.turn, -j.forward, 0, 0] : [0, 0, 0, 0];
  }, 20);
  return true;
})()
