-- The end-to-end test of the Neovim set-up (run by tests/lsp_nvim.rs as
-- `nvim --headless -n -i NONE -u e2e.lua`): with trp.lua's configuration, open an example,
-- break it and receive the diagnostics, hover a built-in, and format the file. What happens is
-- written to $TRP_OUT, one fact a line; the Rust test judges it. Works with Neovim 0.7.
local out = {}
local function log(s)
  table.insert(out, s)
end
local function finish(ok)
  vim.fn.writefile(out, os.getenv("TRP_OUT"))
  vim.cmd(ok and "qall!" or "cquit!")
end

local function main()
  local trp = dofile(os.getenv("TRP_EDITORS") .. "/neovim/trp.lua")
  trp.setup({ cmd = { os.getenv("TRP_BIN"), "lsp" }, init_options = { debounceMs = 20 } })
  vim.cmd("edit " .. vim.fn.fnameescape(os.getenv("TRP_FILE")))
  local buf = vim.api.nvim_get_current_buf()
  log("filetype " .. vim.bo[buf].filetype)
  local attached = vim.wait(10000, function()
    local clients = vim.lsp.buf_get_clients(buf)
    local _, c = next(clients)
    return c ~= nil and c.initialized
  end, 20)
  if not attached then
    log("error: the trp client did not attach")
    return finish(false)
  end
  log("attached")
  local original = vim.api.nvim_buf_get_lines(buf, 0, -1, false)

  -- A broken edit: a misspelt built-in.
  local line_no
  for i, l in ipairs(original) do
    if l:find("closest_obst(S, _, _, A)", 1, true) then
      line_no = i - 1
    end
  end
  local line = original[line_no + 1]
  vim.api.nvim_buf_set_lines(buf, line_no, line_no + 1, false, { (line:gsub("closest_obst", "clsest_obst")) })
  local got = vim.wait(10000, function()
    return #vim.diagnostic.get(buf) > 0
  end, 20)
  if not got then
    log("error: no diagnostics after a broken edit")
    return finish(false)
  end
  for _, d in ipairs(vim.diagnostic.get(buf)) do
    local code = d.code or (d.user_data and d.user_data.lsp and d.user_data.lsp.code) or "?"
    log(string.format("diagnostic %s line %d: %s", code, d.lnum + 1, (d.message:gsub("\n.*", ""))))
  end
  vim.api.nvim_buf_set_lines(buf, line_no, line_no + 1, false, { line })
  local cleared = vim.wait(10000, function()
    return #vim.diagnostic.get(buf) == 0
  end, 20)
  log(cleared and "diagnostics cleared" or "error: diagnostics not cleared")

  -- Hover the built-in.
  local col = line:find("closest_obst", 1, true)
  vim.api.nvim_win_set_cursor(0, { line_no + 1, col })
  local params = vim.lsp.util.make_position_params()
  local responses = vim.lsp.buf_request_sync(buf, "textDocument/hover", params, 5000) or {}
  for _, r in pairs(responses) do
    if r.result and r.result.contents then
      for _, l in ipairs(vim.split(r.result.contents.value, "\n")) do
        log("hover: " .. l)
      end
    end
  end

  -- Out of layout, then formatted back by the server.
  vim.api.nvim_buf_set_lines(buf, line_no, line_no + 1, false, { "   " .. (line:gsub(" :%- ", "   :-   ")) })
  vim.lsp.buf.formatting_sync(nil, 5000)
  local now = vim.api.nvim_buf_get_lines(buf, 0, -1, false)
  log(vim.deep_equal(now, original) and "formatted: canonical" or "error: not formatted back")
  finish(true)
end

vim.api.nvim_create_autocmd("VimEnter", {
  -- Nested: opening the file inside must fire its BufRead and FileType autocommands.
  nested = true,
  callback = function()
    local ok, err = pcall(main)
    if not ok then
      log("error: " .. tostring(err))
      finish(false)
    end
  end,
})
