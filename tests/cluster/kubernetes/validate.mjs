// Validates Kubernetes manifests (YAML, several documents) against the Kubernetes API's schema,
// with two tools from the npm registry whose models are generated from the Kubernetes OpenAPI
// specification:
//  - kubernetes-models (MIT): each object's JSON schema, compiled with ajv: types, enums,
//    required fields, formats (int32, quantities, ...);
//  - @kubernetes/client-node (Apache-2.0): each type's field names, so that a field the API does
//    not have (a typo, a field of a newer or older API) is an error, as under `kubectl apply`'s
//    strict field validation.
// The YAML is read with js-yaml (MIT). Usage: node validate.mjs FILE.yaml...; exit 0 when every
// object is valid, else 1 with one line per error on stderr.
import { readFileSync } from "node:fs";
import * as k8s from "@kubernetes/client-node";
import { loadAll } from "js-yaml";
import { ConfigMap } from "kubernetes-models/v1/ConfigMap";
import { Job } from "kubernetes-models/batch/v1/Job";

// apiVersion/kind: the kubernetes-models class and the client-node type of the object.
const kinds = {
  "v1/ConfigMap": [ConfigMap, "V1ConfigMap"],
  "batch/v1/Job": [Job, "V1Job"],
};

// Every field of `value` must be one that `type` (a client-node model name) has; recursive.
function unknownFields(value, type, path, errors) {
  if (value === null || value === undefined) return;
  let m = /^Array<(.+)>$/.exec(type);
  if (m) {
    if (Array.isArray(value)) value.forEach((v, i) => unknownFields(v, m[1], `${path}[${i}]`, errors));
    return;
  }
  m = /^\{ \[key: string\]: (.+); \}$/.exec(type);
  if (m) {
    if (typeof value === "object") {
      for (const [k, v] of Object.entries(value)) unknownFields(v, m[1], `${path}.${k}`, errors);
    }
    return;
  }
  const model = k8s[type];
  // Scalars (string, number, boolean, Date, IntOrString): the schema check covers them.
  if (typeof model?.getAttributeTypeMap !== "function") return;
  if (typeof value !== "object" || Array.isArray(value)) return;  // reported by the schema check
  const fields = new Map(model.getAttributeTypeMap().map((a) => [a.baseName, a.type]));
  for (const [k, v] of Object.entries(value)) {
    if (!fields.has(k)) {
      errors.push(`${path}.${k}: unknown field (${type} has ${[...fields.keys()].join(", ")})`);
    } else {
      unknownFields(v, fields.get(k), `${path}.${k}`, errors);
    }
  }
}

let failed = false;
for (const file of process.argv.slice(2)) {
  // Parsed as plain data (client-node's loadAllYaml would drop the fields it does not know).
  const docs = loadAll(readFileSync(file, "utf8")).filter((d) => d != null);
  if (docs.length === 0) {
    console.error(`${file}: no Kubernetes object`);
    failed = true;
  }
  docs.forEach((doc, i) => {
    const where = `${file}: object ${i + 1} (${doc.kind} ${doc.metadata?.name})`;
    const entry = kinds[`${doc.apiVersion}/${doc.kind}`];
    if (!entry) {
      console.error(`${where}: apiVersion ${doc.apiVersion} kind ${doc.kind} is not checked here`);
      failed = true;
      return;
    }
    const [Model, type] = entry;
    const errors = [];
    try {
      new Model(doc).validate();
    } catch (e) {
      for (const line of String(e.message).split(/, (?=data)/)) errors.push(line);
    }
    unknownFields(doc, type, "", errors);
    for (const e of errors) console.error(`${where}: ${e}`);
    if (errors.length > 0) failed = true;
    else console.log(`${where}: valid`);
  });
}
process.exit(failed ? 1 : 0);
