#!/usr/bin/env node
// A ground station on quad-sitl's telemetry port (--udp PORT): sends a GCS HEARTBEAT until the
// craft answers, then listens for SECONDS of wall time and checks with node-mavlink that every
// datagram splits into frames with good CRCs. Prints per-message counts and the last HEARTBEAT
// and ATTITUDE as JSON. Exit 0 when HEARTBEAT, ATTITUDE and SYS_STATUS all arrived and no frame
// was bad; 1 otherwise; 77 without node-mavlink.
//   node sitl_link.js PORT SECONDS
'use strict';
const dgram = require('dgram');
let mav;
try {
  mav = require('node-mavlink');
} catch (e) {
  console.log('SKIP: node-mavlink is not installed in ' + __dirname + ' (tools/install-deps)');
  process.exit(77);
}
const { minimal, common, MavLinkPacketSplitter, MavLinkPacketParser, MavLinkProtocolV2 } = mav;
const REGISTRY = { ...minimal.REGISTRY, ...common.REGISTRY };
const port = Number(process.argv[2]);
const seconds = Number(process.argv[3] || 5);
if (!port) {
  console.error('usage: sitl_link.js PORT SECONDS');
  process.exit(2);
}

const sock = dgram.createSocket('udp4');
const splitter = new MavLinkPacketSplitter();
const parser = new MavLinkPacketParser();
splitter.pipe(parser);
const counts = {};
const last = {};
let bytes = 0;
parser.on('data', p => {
  const clazz = REGISTRY[p.header.msgid];
  const name = clazz ? clazz.MSG_NAME : String(p.header.msgid);
  counts[name] = (counts[name] || 0) + 1;
  if (clazz) last[name] = p.protocol.data(p.payload, clazz);
});
sock.on('message', m => {
  bytes += m.length;
  splitter.write(m);
});

const hb = new minimal.Heartbeat();
Object.assign(hb, { type: 6, autopilot: 8, baseMode: 0, customMode: 0, systemStatus: 4, mavlinkVersion: 3 });
let seq = 0;
const proto = new MavLinkProtocolV2(255, 190);
const timer = setInterval(() => sock.send(proto.serialize(hb, seq++ & 0xFF), port, '127.0.0.1'), 200);

setTimeout(() => {
  clearInterval(timer);
  sock.close();
  const replacer = (k, v) => (typeof v === 'bigint' ? v.toString() : v);
  console.log(JSON.stringify({ bytes, counts, invalid: splitter.invalidPackages,
                               heartbeat: last.HEARTBEAT, attitude: last.ATTITUDE,
                               sys_status: last.SYS_STATUS }, replacer));
  const ok = counts.HEARTBEAT > 0 && counts.ATTITUDE > 0 && counts.SYS_STATUS > 0 && splitter.invalidPackages === 0;
  process.exit(ok ? 0 : 1);
}, seconds * 1000);
