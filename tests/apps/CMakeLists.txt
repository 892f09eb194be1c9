# tests of apps/ (owner adds liuw_add_test calls here)
