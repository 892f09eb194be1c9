# tests of io/ (owner adds liuw_add_test calls here)
