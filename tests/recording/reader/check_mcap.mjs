// Reads an MCAP file with the reference reader (@mcap/core, pinned in package.json) twice: once
// through its indexes (McapIndexedReader: footer, summary, chunk and message indexes) and once
// as a stream (McapStreamReader: every record in file order, chunk CRCs checked), and checks
// that both agree and that the file's CRCs are right.
//   node check_mcap.mjs FILE [--expect EXPECTED.jsonl] [--dump TOPIC OUT.jsonl]
// --expect: one {"topic","log_time","publish_time","data"} per line, as the writer wrote them;
//           every one must be read back, with nothing extra.
// --dump:   the messages of TOPIC, in log-time order, one data payload per line.
// --cell:   the file is planner_host's recording of the session whose event log is EVENTLOG:
//           every channel of docs/recording.md present with messages, /cell/log the event log's
//           lines in order, one /cell/decisions message per decision, and the times as written
//           (publish time = the record's own time + the metadata's Unix offset).
// Prints a JSON report on stdout; exit 0 when every check held, 1 (with the failures) otherwise.
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { crc32 } from "@foxglove/crc";
import { readFileSync, writeFileSync } from "node:fs";

const args = process.argv.slice(2);
const file = args[0];
const opt = (name) => {
  const i = args.indexOf(name);
  return i < 0 ? undefined : args.slice(i + 1, i + 3);
};
const bytes = new Uint8Array(readFileSync(file));
const failures = [];
const check = (ok, what) => {
  if (!ok) failures.push(what);
};
const text = new TextDecoder();
const key = (m, topic) => `${topic}|${m.logTime}|${m.publishTime}|${text.decode(m.data)}`;

const readable = {
  size: async () => BigInt(bytes.length),
  read: async (offset, length) => bytes.subarray(Number(offset), Number(offset + length)),
};
const indexed = await McapIndexedReader.Initialize({ readable });
const topicOf = (id) => indexed.channelsById.get(id)?.topic;

// Independent CRC checks (the writer uses zlib's crc32, this @foxglove/crc).
const view = new DataView(bytes.buffer, bytes.byteOffset);
const footerAt = bytes.length - 8 - 29;  // footer record: opcode, length, 8 + 8 + 4 bytes
const summaryStart = Number(view.getBigUint64(footerAt + 9, true));
check(bytes[footerAt] === 0x02, "no footer record before the closing magic");
check(crc32(bytes.subarray(summaryStart, footerAt + 25)) === view.getUint32(footerAt + 25, true), "summary CRC wrong");
const dataEnd = Number(indexed.dataEndOffset);
check(indexed.dataSectionCrc === crc32(bytes.subarray(0, dataEnd)), "data section CRC wrong");

// Through the indexes, every message, in log-time order.
const viaIndex = [];
let last = -1n;
for await (const m of indexed.readMessages({ validateCrcs: true })) {
  check(m.logTime >= last, `indexed read out of log-time order at ${m.logTime}`);
  last = m.logTime;
  viaIndex.push(m);
}
// The stream: every record, in file order.
const stream = new McapStreamReader({ validateCrcs: true });
stream.append(bytes);
const viaStream = [];
const opcodes = {};
const streamChannels = new Map();
for (let r; (r = stream.nextRecord()) !== undefined; ) {
  opcodes[r.type] = (opcodes[r.type] ?? 0) + 1;
  if (r.type === "Channel") streamChannels.set(r.id, r.topic);
  if (r.type === "Message") viaStream.push(r);
}
check(stream.done(), "the stream reader did not reach the end of a complete file");

const counts = {};
for (const m of viaIndex) counts[topicOf(m.channelId)] = (counts[topicOf(m.channelId)] ?? 0) + 1;
const stats = indexed.statistics;
check(stats !== undefined, "no statistics record");
check(Number(stats?.messageCount) === viaIndex.length, "statistics.messageCount differs from the messages read");
check(viaStream.length === viaIndex.length, `stream read ${viaStream.length} messages, indexes ${viaIndex.length}`);
for (const [id, n] of stats?.channelMessageCounts ?? []) {
  check(Number(n) === (counts[topicOf(id)] ?? 0), `statistics count of ${topicOf(id)} is ${n}, read ${counts[topicOf(id)] ?? 0}`);
}
const streamKeys = viaStream.map((m) => key(m, streamChannels.get(m.channelId))).sort();
const indexKeys = viaIndex.map((m) => key(m, topicOf(m.channelId))).sort();
check(JSON.stringify(streamKeys) === JSON.stringify(indexKeys), "indexed and streamed messages differ");
for (const ci of indexed.chunkIndexes) {
  check(ci.messageStartTime <= ci.messageEndTime, `chunk at ${ci.chunkStartOffset}: start after end`);
}
if (viaIndex.length > 0) {
  check(stats.messageStartTime === viaIndex[0].logTime, "statistics start time is not the first message's");
  check(stats.messageEndTime === viaIndex[viaIndex.length - 1].logTime, "statistics end time is not the last message's");
}

const expect = opt("--expect");
if (expect) {
  const want = readFileSync(expect[0], "utf8").split("\n").filter((l) => l.length > 0).map((l) => {
    const e = JSON.parse(l);
    return `${e.topic}|${e.log_time}|${e.publish_time}|${e.data}`;
  }).sort();
  check(JSON.stringify(want) === JSON.stringify(indexKeys), `read back differs from what was written (${want.length} written, ${indexKeys.length} read)`);
}
const dump = opt("--dump");
if (dump) {
  const lines = viaIndex.filter((m) => topicOf(m.channelId) === dump[0]).map((m) => text.decode(m.data));
  writeFileSync(dump[1], lines.map((l) => l + "\n").join(""));
}
const metadata = {};
for await (const m of indexed.readMetadata()) metadata[m.name] = Object.fromEntries(m.metadata);
const cell = opt("--cell");
if (cell) checkCell(readFileSync(cell[0], "utf8").split("\n").filter((l) => l.length > 0));

function checkCell(logLines) {
  const topics = [...indexed.channelsById.values()].map((c) => c.topic);
  for (const t of ["/cell/log", "/cell/decisions", "/tracking/spheres", "/tracking/humans", "/robot/joint_states", "/safety/status"]) {
    check((counts[t] ?? 0) > 0, `channel ${t} missing or empty`);
  }
  check(topics.some((t) => /^\/sensors\/\d+\/skeleton$/.test(t)), "no /sensors/<id>/skeleton channel");
  check(topics.some((t) => /^\/control_points\/[^/]+\/scan$/.test(t)), "no /control_points/<cp>/scan channel");
  for (const m of viaIndex.filter((x) => /^\/control_points\//.test(topicOf(x.channelId)))) {
    const c = JSON.parse(text.decode(m.data));
    const n = Buffer.from(c.data, "base64").length;
    check(n > 0 && n % c.point_stride === 0 && c.fields.length === 3, `${topicOf(m.channelId)}: a cloud of ${n} bytes, stride ${c.point_stride}`);
  }
  for (const s of indexed.schemasById.values()) check(s.encoding === "jsonschema" && JSON.parse(text.decode(s.data)).title === s.name, `schema ${s.name} is no JSON Schema titled by its name`);
  for (const c of indexed.channelsById.values()) check(c.messageEncoding === "json", `channel ${c.topic} is not json`);
  const offset = BigInt(metadata.hybridcell?.unix_minus_monotonic_ns ?? 0);
  check(metadata.hybridcell?.format === "hybridcell-cell-recording/1", "no hybridcell metadata record");
  const of = (topic) => viaIndex.filter((m) => topicOf(m.channelId) === topic);
  // Log time order may differ from file order only between threads; /cell/log has one writer.
  const log = viaStream.filter((m) => streamChannels.get(m.channelId) === "/cell/log");
  check(log.length === logLines.length, `/cell/log has ${log.length} records, the event log ${logLines.length} lines`);
  log.forEach((m, i) => {
    const line = text.decode(m.data);
    check(line === logLines[i], `/cell/log record ${i + 1} differs from event-log line ${i + 1}`);
    const j = JSON.parse(line);
    if (typeof j.t === "number") {
      check(m.publishTime === BigInt(Math.round(j.t * 1e6)) * 1000n + offset, `/cell/log record ${i + 1}: publish time is not t ${j.t} + offset`);
    }
  });
  const decisions = logLines.filter((l) => JSON.parse(l).type === "decision").length;
  check(of("/cell/decisions").length === decisions, `/cell/decisions has ${of("/cell/decisions").length}, the log ${decisions} decisions`);
  for (const m of viaIndex) {
    const topic = topicOf(m.channelId);
    if (!/^\/sensors\//.test(topic)) continue;
    const f = JSON.parse(text.decode(m.data));
    check(m.publishTime === BigInt(f.capture_time_us) * 1000n + offset, `${topic} frame ${f.frame_seq}: publish time is not its capture time`);
    check(topic === `/sensors/${f.sensor_id}/skeleton`, `${topic} carries sensor ${f.sensor_id}`);
  }
}
const timesOf = {};
for (const m of viaIndex) {
  const t = (timesOf[topicOf(m.channelId)] ??= []);
  if (t.length < 100000) t.push([String(m.logTime), String(m.publishTime)]);
}

console.log(JSON.stringify({
  file, profile: indexed.header.profile, library: indexed.header.library,
  schemas: [...indexed.schemasById.values()].map((s) => ({ id: s.id, name: s.name, encoding: s.encoding })),
  channels: [...indexed.channelsById.values()].map((c) => ({ id: c.id, topic: c.topic, schema_id: c.schemaId, encoding: c.messageEncoding })),
  counts, chunks: indexed.chunkIndexes.length, opcodes, metadata,
  start_ns: String(stats?.messageStartTime), end_ns: String(stats?.messageEndTime),
  failures,
}));
if (opt("--times")) writeFileSync(opt("--times")[0], JSON.stringify(timesOf));
process.exit(failures.length === 0 ? 0 : 1);
