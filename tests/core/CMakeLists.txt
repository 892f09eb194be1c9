# tests of core/ (owner adds liuw_add_test calls here)
