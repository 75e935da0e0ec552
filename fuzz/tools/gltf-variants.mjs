// Writes variants of a .gltf/.glb for the fuzz corpus (no dependencies):
//   node gltf-variants.mjs noreq IN OUT      IN without extensionsRequired (the
//       extensions stay in extensionsUsed), so that mutations of optimiser
//       output get past the required-extension check into the importer;
//       exits 3 when IN requires nothing (no file written).
//   node gltf-variants.mjs embed IN OUT.gltf IN as one .gltf: the GLB BIN chunk
//       (or buffer 0) as a base64 data: URI.
import { readFileSync, writeFileSync } from "node:fs";

function parse(bytes) {
  if (bytes.subarray(0, 4).toString("latin1") === "glTF") {
    let at = 12, json = null, bin = null;
    while (at + 8 <= bytes.length) {
      const len = bytes.readUInt32LE(at), type = bytes.readUInt32LE(at + 4);
      const body = bytes.subarray(at + 8, at + 8 + len);
      if (type === 0x4e4f534a) json = JSON.parse(body.toString("utf8"));
      else if (type === 0x004e4942) bin = body;
      at += 8 + len;
    }
    return { json, bin };
  }
  return { json: JSON.parse(bytes.toString("utf8").replace(/^\uFEFF/, "")), bin: null };
}

function glb(json, bin) {
  let js = Buffer.from(JSON.stringify(json), "utf8");
  js = Buffer.concat([js, Buffer.alloc((4 - (js.length % 4)) % 4, 0x20)]);
  const parts = [chunk(js, 0x4e4f534a)];
  if (bin) parts.push(chunk(Buffer.concat([bin, Buffer.alloc((4 - (bin.length % 4)) % 4)]), 0x004e4942));
  const body = Buffer.concat(parts);
  const header = Buffer.alloc(12);
  header.write("glTF", 0, "latin1");
  header.writeUInt32LE(2, 4);
  header.writeUInt32LE(12 + body.length, 8);
  return Buffer.concat([header, body]);
}

function chunk(data, type) {
  const h = Buffer.alloc(8);
  h.writeUInt32LE(data.length, 0);
  h.writeUInt32LE(type, 4);
  return Buffer.concat([h, data]);
}

const [mode, input, output] = process.argv.slice(2);
const bytes = readFileSync(input);
const isGlb = bytes.subarray(0, 4).toString("latin1") === "glTF";
const { json, bin } = parse(bytes);
if (mode === "noreq") {
  if (!json.extensionsRequired || json.extensionsRequired.length === 0) process.exit(3);
  delete json.extensionsRequired;
  writeFileSync(output, isGlb ? glb(json, bin) : JSON.stringify(json));
} else if (mode === "embed") {
  if (bin && json.buffers && json.buffers[0] && json.buffers[0].uri === undefined) {
    json.buffers[0].uri = "data:application/octet-stream;base64," + bin.toString("base64");
  }
  writeFileSync(output, JSON.stringify(json));
} else {
  console.error(`unknown mode ${mode}`);
  process.exit(2);
}
