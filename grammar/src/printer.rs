//! placeholder
pub fn print(_m: &crate::ast::Module) -> String { String::new() }
pub fn format(_s: &str) -> Result<String, Vec<crate::SyntaxError>> { Ok(String::new()) }
