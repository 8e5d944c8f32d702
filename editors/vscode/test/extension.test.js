// Checks of the VS Code extension without VS Code (node's test runner: `npm test` here):
// the manifest points at files that exist and agree with each other, the language
// configuration is what the language needs, and the TextMate grammar, run by VS Code's own
// engine (vscode-textmate with the oniguruma regex library), gives every keyword, comment,
// number, unit, action and built-in type of the examples in examples/nav its scope. The
// keywords are read from the parser's grammar (grammar/src/trp.lalrpop), so a keyword added
// there and not here fails this test.
"use strict";

const test = require("node:test");
const assert = require("node:assert/strict");
const fs = require("node:fs");
const path = require("node:path");
const vsctm = require("vscode-textmate");
const oniguruma = require("vscode-oniguruma");

const ext = path.join(__dirname, "..");
const repo = path.join(ext, "..", "..");
const readJson = (p) => JSON.parse(fs.readFileSync(p, "utf8"));
const manifest = readJson(path.join(ext, "package.json"));

test("the manifest declares the language, its configuration and its grammar", () => {
  assert.equal(typeof manifest.engines.vscode, "string");
  assert.ok(fs.existsSync(path.join(ext, manifest.main)), `main ${manifest.main} exists`);
  const [lang] = manifest.contributes.languages;
  assert.equal(lang.id, "trp");
  assert.deepEqual(lang.extensions, [".trp"]);
  assert.ok(fs.existsSync(path.join(ext, lang.configuration)), "language configuration exists");
  const [g] = manifest.contributes.grammars;
  assert.equal(g.language, lang.id);
  const grammar = readJson(path.join(ext, g.path));
  assert.equal(grammar.scopeName, g.scopeName, "the grammar's scope is the manifest's");
  assert.equal(g.scopeName, "source.trp");
  // The client's setting is the one extension.js reads.
  const js = fs.readFileSync(path.join(ext, manifest.main), "utf8");
  for (const key of Object.keys(manifest.contributes.configuration.properties)) {
    const short = key.replace(/^trp\./, "");
    assert.ok(js.includes(`"${short}"`), `extension.js reads the setting ${key}`);
  }
});

test("the language configuration: line comments and brackets of the language", () => {
  const [lang] = manifest.contributes.languages;
  const conf = readJson(path.join(ext, lang.configuration));
  assert.equal(conf.comments.lineComment, "//");
  const pairs = conf.brackets.map(([o, c]) => o + c).sort();
  assert.deepEqual(pairs, ["()", "{}"]);
  for (const p of conf.autoClosingPairs) {
    assert.ok(pairs.includes(p.open + p.close), `auto-closing ${p.open}${p.close} is a bracket`);
  }
  const word = new RegExp(`^(?:${conf.wordPattern})$`);
  for (const w of ["closest_obst", "State", "_Name", "go_fwd"]) {
    assert.ok(word.test(w), `${w} is one word`);
  }
  assert.ok(new RegExp(conf.indentationRules.increaseIndentPattern).test("trp w(S: State) -> Action {"));
  assert.ok(new RegExp(conf.indentationRules.decreaseIndentPattern).test("    }"));
});

/// The keywords of the language, from the parser's token table.
function keywords() {
  const lalrpop = fs.readFileSync(path.join(repo, "grammar", "src", "trp.lalrpop"), "utf8");
  const out = [...lalrpop.matchAll(/^\s*"([a-z]+)" => Token::[A-Z][a-z]+,$/gm)].map((m) => m[1]);
  assert.ok(out.length >= 10, `keywords read from trp.lalrpop: ${out}`);
  return out;
}

async function loadGrammar() {
  const wasm = fs.readFileSync(path.join(path.dirname(require.resolve("vscode-oniguruma")), "onig.wasm"));
  await oniguruma.loadWASM(wasm.buffer.slice(wasm.byteOffset, wasm.byteOffset + wasm.byteLength));
  const registry = new vsctm.Registry({
    onigLib: Promise.resolve({
      createOnigScanner: (patterns) => new oniguruma.OnigScanner(patterns),
      createOnigString: (s) => new oniguruma.OnigString(s),
    }),
    loadGrammar: async (scopeName) => {
      const [g] = manifest.contributes.grammars.filter((g) => g.scopeName === scopeName);
      if (!g) return null;
      const file = path.join(ext, g.path);
      return vsctm.parseRawGrammar(fs.readFileSync(file, "utf8"), file);
    },
  });
  return registry.loadGrammar("source.trp");
}

/// Every token of a file: its text, line and scopes.
function tokenize(grammar, text) {
  const out = [];
  let stack = vsctm.INITIAL;
  text.split("\n").forEach((line, n) => {
    const r = grammar.tokenizeLine(line, stack);
    for (const t of r.tokens) {
      out.push({ text: line.slice(t.startIndex, t.endIndex), line: n + 1, scopes: t.scopes });
    }
    stack = r.ruleStack;
  });
  return out;
}

const ACTIONS = ["go_fwd", "go_backward", "turn_left", "turn_right", "stop"];
const TYPES = ["State", "Landmark", "Pose", "Point", "Meters", "Radians", "Real", "Bool", "Action"];

test("the TextMate grammar scopes every part of the examples", async () => {
  const grammar = await loadGrammar();
  assert.ok(grammar, "the grammar loads");
  const kws = keywords();
  const dir = path.join(repo, "examples", "nav");
  const files = fs.readdirSync(dir).filter((f) => f.endsWith(".trp")).sort();
  assert.ok(files.length > 0, "examples/nav has .trp files");
  const seen = new Set();
  for (const f of files) {
    const text = fs.readFileSync(path.join(dir, f), "utf8");
    const tokens = tokenize(grammar, text);
    const where = (t) => `${f}:${t.line} \`${t.text}\` has ${t.scopes.join(" ")}`;
    const has = (t, prefix) => t.scopes.some((s) => s.startsWith(prefix));
    for (const t of tokens) {
      assert.equal(t.scopes[0], "source.trp", where(t));
      const word = t.text.trim();
      const inComment = has(t, "comment.");
      if (t.text.trimStart().startsWith("//")) {
        assert.ok(inComment, `a comment: ${where(t)}`);
        const doc = /^\s*\/\/[/!](?!\/)/.test(t.text);
        assert.equal(has(t, "comment.line.documentation"), doc, `doc comment or not: ${where(t)}`);
        seen.add("comment");
        continue;
      }
      assert.ok(!inComment, `code is not a comment: ${where(t)}`);
      if (kws.includes(word)) {
        assert.ok(has(t, "keyword."), `a keyword: ${where(t)}`);
        seen.add(`keyword ${word}`);
      } else if (ACTIONS.includes(word)) {
        assert.ok(has(t, "support.function.action"), `an action: ${where(t)}`);
        seen.add("action");
      } else if (TYPES.includes(word)) {
        assert.ok(has(t, "support.type.builtin"), `a built-in type: ${where(t)}`);
        seen.add("type");
      } else if (/^[0-9]+(\.[0-9]+)?$/.test(word)) {
        assert.ok(has(t, "constant.numeric"), `a number: ${where(t)}`);
        seen.add("number");
      } else if (["m", "rad", "deg"].includes(word)) {
        assert.ok(has(t, "keyword.other.unit"), `a unit: ${where(t)}`);
        seen.add("unit");
      } else if (/^_?[A-Z][A-Za-z0-9_]*$/.test(word)) {
        assert.ok(has(t, "variable."), `a variable or type name: ${where(t)}`);
      } else if (/^[a-z][A-Za-z0-9_]*$/.test(word)) {
        assert.ok(has(t, "entity.name.function") || has(t, "variable.other.constant") || has(t, "constant.language"), `a name: ${where(t)}`);
      } else if (word === ":-") {
        assert.ok(has(t, "keyword.operator.rule"), where(t));
      }
    }
  }
  // The examples exercise every class checked above, and a learn block's keywords.
  for (const s of ["comment", "action", "type", "number", "unit", "keyword learn", "keyword head", "keyword body", "keyword set", "keyword trp", "keyword goal"]) {
    assert.ok(seen.has(s), `the examples have a ${s}`);
  }
});

test("every keyword of the parser is a keyword of the grammar", async () => {
  const grammar = await loadGrammar();
  for (const kw of keywords()) {
    const [t] = tokenize(grammar, `${kw} `).filter((t) => t.text === kw);
    assert.ok(t, `\`${kw}\` is one token`);
    assert.ok(t.scopes.some((s) => s.startsWith("keyword.")), `\`${kw}\` has ${t.scopes.join(" ")}`);
  }
});
