// The VS Code client of the trp language server: runs `trp lsp` over stdio for .trp files.
// Install: `npm install` in this folder, then `npx @vscode/vsce package` and install the .vsix
// (see the book, "Editors").
"use strict";

const vscode = require("vscode");
const { LanguageClient, TransportKind } = require("vscode-languageclient/node");

let client;

function activate(context) {
  const command = vscode.workspace.getConfiguration("trp").get("server.path", "trp");
  const serverOptions = {
    run: { command, args: ["lsp"], transport: TransportKind.stdio },
    debug: { command, args: ["lsp"], transport: TransportKind.stdio },
  };
  const clientOptions = {
    documentSelector: [{ scheme: "file", language: "trp" }, { scheme: "untitled", language: "trp" }],
  };
  client = new LanguageClient("trp", "trp language server", serverOptions, clientOptions);
  context.subscriptions.push(client);
  return client.start();
}

function deactivate() {
  return client ? client.stop() : undefined;
}

module.exports = { activate, deactivate };
