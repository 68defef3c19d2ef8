// The independent side of tests/ros2/wire_test.cpp: ROS 2 Humble's official message
// definitions (@foxglove/rosmsg-msgs-common) and Foxglove's CDR serialiser
// (@foxglove/rosmsg2-serialization), neither written by CMAP.
//
//   node wire_codec.mjs decode DIR   every DIR/<pkg>.<Type>.cmap.cdr -> <pkg>.<Type>.node.json
//   node wire_codec.mjs encode DIR   every DIR/<pkg>.<Type>.expected.json -> <pkg>.<Type>.node.cdr
//
// A decoded JSON is {"message": ..., "trailing_bytes": bool, "bytes_read": n}; typed arrays
// become plain arrays. Encoding refuses a JSON field the definition does not have (the
// writer would silently drop it), so a misnamed field fails the test instead of vanishing.
// Exits 1 with the reason on any error.
import { readFileSync, readdirSync, writeFileSync } from "node:fs";
import { join } from "node:path";
import { ros2humble } from "@foxglove/rosmsg-msgs-common";
import { MessageReader, MessageWriter } from "@foxglove/rosmsg2-serialization";

// "nav_msgs.Odometry" -> [definition of nav_msgs/Odometry, then every other definition].
function definitionsFor(stem) {
  const name = stem.replace(".", "/");
  const root = ros2humble[name];
  if (!root) throw new Error(`no ROS 2 Humble definition of ${name}`);
  return [root, ...Object.values(ros2humble).filter((d) => d !== root)];
}

function plain(value) {
  if (ArrayBuffer.isView(value)) return Array.from(value);
  if (Array.isArray(value)) return value.map(plain);
  if (value !== null && typeof value === "object") {
    return Object.fromEntries(Object.entries(value).map(([k, v]) => [k, plain(v)]));
  }
  return value;
}

// Throws on a key of `message` that type `typeName` does not define.
function checkFields(message, typeName, path) {
  if (typeName === "time" || typeName === "duration") return;
  const definition = ros2humble[typeName];
  if (!definition) return;  // a primitive
  const fields = new Map(definition.definitions.filter((f) => !f.isConstant).map((f) => [f.name, f]));
  for (const [key, value] of Object.entries(message)) {
    const field = fields.get(key);
    if (!field) throw new Error(`${path}: ${typeName} has no field '${key}'`);
    if (!field.isComplex) continue;
    const items = field.isArray ? value : [value];
    items.forEach((item, i) => checkFields(item, field.type, `${path}.${key}${field.isArray ? `[${i}]` : ""}`));
  }
}

function decode(dir, file) {
  const stem = file.slice(0, -".cmap.cdr".length);
  const reader = new MessageReader(definitionsFor(stem));
  const bytes = readFileSync(join(dir, file));
  const message = plain(reader.readMessage(bytes));
  const out = { message, trailing_bytes: reader.lastReadHadTrailingBytes(), bytes_read: reader.lastReadByteLength() };
  writeFileSync(join(dir, `${stem}.node.json`), JSON.stringify(out));
}

function encode(dir, file) {
  const stem = file.slice(0, -".expected.json".length);
  const message = JSON.parse(readFileSync(join(dir, file), "utf8"));
  checkFields(message, stem.replace(".", "/"), stem);
  const writer = new MessageWriter(definitionsFor(stem));
  writeFileSync(join(dir, `${stem}.node.cdr`), writer.writeMessage(message));
}

const [mode, dir] = process.argv.slice(2);
const suffix = { decode: ".cmap.cdr", encode: ".expected.json" }[mode];
if (!suffix || !dir) {
  console.error("usage: node wire_codec.mjs decode|encode DIR");
  process.exit(2);
}
try {
  const files = readdirSync(dir).filter((f) => f.endsWith(suffix));
  if (files.length === 0) throw new Error(`no *${suffix} in ${dir}`);
  for (const file of files) (mode === "decode" ? decode : encode)(dir, file);
} catch (error) {
  console.error(`wire_codec.mjs ${mode}: ${error.message}`);
  process.exit(1);
}
