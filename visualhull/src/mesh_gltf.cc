// Copyright poseinit authors.
// (to be written)
