// kata's reference web display: decodes the pose and move-event packets the WebSocket
// /pose delivers (the same bytes as kata's UDP datagrams, docs/protocol.md), checking
// size, magic, version and CRC-32 as the C++ decoder does, and draws the actor's stick
// figure for the newest pose once per screen refresh. Reconnects by itself.
"use strict";

const kata = (() => {
  // ---- the wire format (docs/protocol.md)
  const POSE_BYTES = 48, MOVE_BYTES = 56, VERSION = 1, NONE = 0xffff, WHOLE_MOTION = 0xfffe;
  const CRC_TABLE = (() => {
    const table = new Uint32Array(256);
    for (let n = 0; n < 256; n++) {
      let c = n;
      for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
      table[n] = c >>> 0;
    }
    return table;
  })();
  function crc32(bytes, length) {  // zlib's CRC-32 (IEEE 802.3), as the engine's
    let c = 0xffffffff;
    for (let i = 0; i < length; i++) c = CRC_TABLE[(c ^ bytes[i]) & 0xff] ^ (c >>> 8);
    return (c ^ 0xffffffff) >>> 0;
  }
  function magicIs(view, text) {
    for (let i = 0; i < 4; i++) if (view.getUint8(i) !== text.charCodeAt(i)) return false;
    return true;
  }
  // {kind: "pose"|"move", ...fields} or {error: "what"}.
  function decode(buffer) {
    const bytes = new Uint8Array(buffer), view = new DataView(buffer);
    if (bytes.length !== POSE_BYTES && bytes.length !== MOVE_BYTES) return {error: "size " + bytes.length};
    const pose = bytes.length === POSE_BYTES;
    if (!magicIs(view, pose ? "KATA" : "KMOV")) return {error: "bad magic"};
    if (view.getUint8(4) !== VERSION) return {error: "bad version"};
    const crcAt = bytes.length - 4;
    if (crc32(bytes, crcAt) !== view.getUint32(crcAt, true)) return {error: "bad CRC"};
    if (view.getUint16(10, true) !== 0) return {error: "reserved not zero"};
    if (pose) {
      return {kind: "pose", flags: view.getUint8(5), motion: view.getUint16(6, true),
              primitive: view.getUint16(8, true), sequence: view.getUint32(12, true),
              actorFrame: view.getUint32(32, true), estimate: view.getFloat32(36, true),
              score: view.getFloat32(40, true)};
    }
    if (view.getUint8(5) !== 0) return {error: "reserved not zero"};
    return {kind: "move", motion: view.getUint16(6, true), primitive: view.getUint16(8, true),
            sequence: view.getUint32(12, true), poseSequence: view.getUint32(16, true),
            peakSpeed: view.getFloat32(20, true), quality: view.getFloat32(48, true),
            durationS: Number(view.getBigUint64(32, true) - view.getBigUint64(24, true)) * 1e-9};
  }

  // ---- the actor (GET /actor.json, schema kata-actor-1)
  let actor = null;
  function motionName(id) { return actor && id < actor.motions.length ? actor.motions[id].name : null; }
  function primitiveName(motion, id) {
    if (id === NONE) return "-";
    if (id === WHOLE_MOTION) return "whole motion";
    const m = actor && motion < actor.motions.length ? actor.motions[motion] : null;
    return m && id < m.primitives.length ? m.primitives[id].name : null;
  }
  // Group centres of one actor frame: the mean of each group's valid markers.
  function joints(motion, frame) {
    const m = actor.motions[motion], xyz = m.positions, n = actor.markers.length, base = frame * n * 3;
    return actor.groups.map(members => {
      let x = 0, y = 0, z = 0, count = 0;
      for (const i of members) {
        const px = xyz[base + 3 * i];
        if (px === null) continue;
        x += px; y += xyz[base + 3 * i + 1]; z += xyz[base + 3 * i + 2]; count++;
      }
      return count ? [x / count, y / count, z / count] : null;
    });
  }

  // ---- drawing: a side view (z up; across, the horizontal axis the motion spans most)
  // fitted to the motion's frames once, so the figure does not jump between packets
  const canvas = document.getElementById("figure"), g = canvas.getContext("2d");
  const views = new Map();
  function viewOf(motion) {
    if (views.has(motion)) return views.get(motion);
    const p = actor.motions[motion].positions;
    const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
    for (let i = 0; i < p.length; i += 3) {
      if (p[i] === null) continue;
      for (let k = 0; k < 3; k++) { lo[k] = Math.min(lo[k], p[i + k]); hi[k] = Math.max(hi[k], p[i + k]); }
    }
    const across = hi[0] - lo[0] >= hi[1] - lo[1] ? 0 : 1;
    const v = {across, lo: [lo[across], lo[2]], hi: [hi[across], hi[2]]};
    views.set(motion, v);
    return v;
  }
  let latest = null, drawn = null;
  function draw() {
    requestAnimationFrame(draw);
    if (canvas.width !== canvas.clientWidth || canvas.height !== canvas.clientHeight) {
      canvas.width = canvas.clientWidth; canvas.height = canvas.clientHeight; drawn = null;
    }
    if (latest === drawn) return;
    drawn = latest;
    g.fillStyle = "#111"; g.fillRect(0, 0, canvas.width, canvas.height);
    if (!actor || !latest || latest.motion >= actor.motions.length) return;
    const m = actor.motions[latest.motion];
    if (latest.actorFrame >= m.frames) return;
    const v = viewOf(latest.motion), top = document.getElementById("band").offsetHeight;
    const w = canvas.width, h = canvas.height - top;
    const scale = 0.9 * Math.min(w / Math.max(1, v.hi[0] - v.lo[0]), h / Math.max(1, v.hi[1] - v.lo[1]));
    const cx = (v.lo[0] + v.hi[0]) / 2, cz = (v.lo[1] + v.hi[1]) / 2;
    const at = p => [w / 2 + (p[v.across] - cx) * scale, top + h / 2 - (p[2] - cz) * scale];
    const js = joints(latest.motion, latest.actorFrame);
    g.strokeStyle = latest.flags & 0x10 ? "#6af" : "#fc4"; g.lineWidth = Math.max(3, scale * 40); g.lineCap = "round";
    for (const [a, b] of actor.bones) {
      if (!js[a] || !js[b]) continue;
      const [ax, ay] = at(js[a]), [bx, by] = at(js[b]);
      g.beginPath(); g.moveTo(ax, ay); g.lineTo(bx, by); g.stroke();
    }
    if (actor.head >= 0 && js[actor.head]) {
      const [hx, hy] = at(js[actor.head]);
      g.fillStyle = g.strokeStyle; g.beginPath(); g.arc(hx, hy, Math.max(6, scale * 110), 0, 2 * Math.PI); g.fill();
    }
  }

  // ---- the link
  const text = (id, value) => { document.getElementById(id).textContent = value; };
  let packets = 0, rejected = 0;
  function onPacket(buffer) {
    const p = decode(buffer);
    if (p.error) { text("rejected", ++rejected); return; }
    if (p.kind === "move") {
      text("last-move", (motionName(p.motion) ?? p.motion) + " / " + (primitiveName(p.motion, p.primitive) ?? p.primitive)
           + " " + p.durationS.toFixed(2) + " s, quality " + p.quality.toFixed(2));
      return;
    }
    text("packets", ++packets);
    latest = p;
    if (p.motion === NONE) { text("motion", "-"); text("primitive", "-"); text("actor-frame", "-"); return; }
    text("motion", motionName(p.motion) ?? "unknown " + p.motion);
    text("primitive", primitiveName(p.motion, p.primitive) ?? "unknown " + p.primitive);
    text("actor-frame", p.actorFrame);
  }
  function connect() {
    const socket = new WebSocket((location.protocol === "https:" ? "wss://" : "ws://") + location.host + "/pose");
    socket.binaryType = "arraybuffer";
    socket.onopen = () => { text("state", "open"); document.getElementById("state").className = ""; };
    socket.onmessage = event => onPacket(event.data);
    socket.onclose = () => {
      text("state", "closed, retrying"); document.getElementById("state").className = "closed";
      setTimeout(start, 1000);  // kata restarting: try again, and take its (maybe new) tables
    };
  }
  function start() {
    fetch("/actor.json", {cache: "no-store"})
      .then(r => { if (!r.ok) throw new Error("HTTP " + r.status); return r.json(); })
      .then(a => {
        if (a.schema !== "kata-actor-1") throw new Error("actor.json schema " + a.schema);
        actor = a; views.clear(); drawn = null; connect();
      })
      .catch(() => { text("state", "no kata, retrying"); setTimeout(start, 1000); });
  }
  start();
  requestAnimationFrame(draw);
  return {decode, crc32};
})();
