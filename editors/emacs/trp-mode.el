;;; trp-mode.el --- .trp files with the trp language server through eglot  -*- lexical-binding: t; -*-

;; A small major mode (comments, keywords, brackets) and the eglot set-up for `trp lsp'.
;; Load it with (load "/path/to/editors/emacs/trp-mode.el") in init.el; Emacs 29 ships eglot.

(require 'eglot)

(defvar trp-mode-syntax-table
  (let ((table (make-syntax-table)))
    (modify-syntax-entry ?/ ". 12" table)
    (modify-syntax-entry ?\n ">" table)
    (modify-syntax-entry ?_ "w" table)
    table)
  "Syntax table of `trp-mode': `//' comments, `_' in words.")

(defconst trp-font-lock-keywords
  `((,(regexp-opt '("use" "enum" "pred" "extern" "concept" "trp" "learn" "goal" "not"
                    "head" "body" "compare" "set") 'words)
     . font-lock-keyword-face)
    (,(regexp-opt '("State" "Landmark" "Pose" "Point" "Meters" "Radians" "Real" "Bool" "Action")
                  'words)
     . font-lock-type-face)
    ("\\_<[A-Z_][A-Za-z0-9_]*\\_>" . font-lock-variable-name-face))
  "Highlighting of `trp-mode'.")

;;;###autoload
(define-derived-mode trp-mode prog-mode "trp"
  "Major mode for teleo-reactive programs (.trp)."
  (setq-local comment-start "// ")
  (setq-local comment-end "")
  (setq-local font-lock-defaults '(trp-font-lock-keywords)))

;;;###autoload
(add-to-list 'auto-mode-alist '("\\.trp\\'" . trp-mode))
(add-to-list 'eglot-server-programs '(trp-mode "trp" "lsp"))
(add-hook 'trp-mode-hook #'eglot-ensure)

(provide 'trp-mode)
;;; trp-mode.el ends here
