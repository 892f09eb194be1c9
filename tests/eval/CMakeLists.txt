# tests of eval/ (owner adds liuw_add_test calls here)
