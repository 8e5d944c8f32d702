-- Neovim (0.7 or newer, built-in LSP client) set-up for .trp files: filetype, comments, and
-- the trp language server (`trp lsp`) started once per project root and attached to every
-- .trp buffer. Use: put this file on the runtimepath as lua/trp.lua and call
--   require("trp").setup({ cmd = { "trp", "lsp" } })
-- or `dofile("/path/to/editors/neovim/trp.lua").setup({})` from init.lua.
local M = {}

local clients = {}

local function root_of(path)
  -- The nearest folder with a .git, else the file's folder.
  local dir = vim.fn.fnamemodify(path, ":p:h")
  local git = vim.fn.finddir(".git", dir .. ";")
  if git ~= "" then
    return vim.fn.fnamemodify(git, ":p:h:h")
  end
  return dir
end

function M.setup(opts)
  opts = opts or {}
  local cmd = opts.cmd or { "trp", "lsp" }
  local group = vim.api.nvim_create_augroup("trp_lsp", { clear = true })
  -- An autocommand rather than vim.filetype.add: Neovim 0.7 reads the Lua filetype table
  -- only when `g:do_filetype_lua` is set.
  vim.api.nvim_create_autocmd({ "BufRead", "BufNewFile" }, {
    group = group,
    pattern = "*.trp",
    callback = function(args)
      vim.bo[args.buf].filetype = "trp"
    end,
  })
  vim.api.nvim_create_autocmd("FileType", {
    group = group,
    pattern = "trp",
    callback = function(args)
      vim.bo[args.buf].commentstring = "// %s"
      vim.bo[args.buf].comments = "://!,:///,://"
      local root = root_of(vim.api.nvim_buf_get_name(args.buf))
      local id = clients[root]
      if id == nil or vim.lsp.get_client_by_id(id) == nil then
        id = vim.lsp.start_client({
          name = "trp",
          cmd = cmd,
          root_dir = root,
          init_options = opts.init_options,
          on_attach = opts.on_attach,
        })
        clients[root] = id
      end
      if id ~= nil then
        vim.lsp.buf_attach_client(args.buf, id)
      end
    end,
  })
end

return M
